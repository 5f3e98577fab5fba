#include "qnav/exploration/observation_nodes.hpp"

#include <limits>

#include "qnav/memory/memory_graph.hpp"

namespace qnav::exploration {

void ObservationNodes::use_memory(const MemoryGraph& memory) {
  from_memory_ = true;
  positions_.clear();
  for (const auto& o : memory.observations()) positions_.push_back(o.position);
}

void ObservationNodes::connect(std::vector<ActionNode>& nodes, const OccupancyMap& map, SafePathField& field) const {
  if (positions_.empty()) return;
  for (auto& n : nodes) {
    int best = 0;
    for (int i = 1; i < static_cast<int>(positions_.size()); ++i)
      if ((positions_[i] - n.viewpoint.position).squaredNorm() < (positions_[best] - n.viewpoint.position).squaredNorm())
        best = i;
    n.observation_node = best;
    // The field already holds the path from the current pose: reuse it for a node at the pose.
    if ((positions_[best] - here_).squaredNorm() < 1e-12 && n.path_length >= 0)
      n.edge_weight = n.path_length;
    else
      n.edge_weight = field.astar_length(map, positions_[best], n.viewpoint.position);
  }
}

}  // namespace qnav::exploration

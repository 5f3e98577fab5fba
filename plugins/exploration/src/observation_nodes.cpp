#include "qnav/exploration/observation_nodes.hpp"

#include <limits>

namespace qnav::exploration {

void ObservationNodes::connect(std::vector<ActionNode>& nodes, const OccupancyMap& map, SafePathField& field) const {
  if (positions_.empty()) return;
  for (auto& n : nodes) {
    int best = 0;
    for (int i = 1; i < static_cast<int>(positions_.size()); ++i)
      if ((positions_[i] - n.viewpoint.position).squaredNorm() < (positions_[best] - n.viewpoint.position).squaredNorm())
        best = i;
    n.observation_node = best;
    if (best + 1 == static_cast<int>(positions_.size()) && n.path_length >= 0)
      n.edge_weight = n.path_length;
    else
      n.edge_weight = field.astar_length(map, positions_[best], n.viewpoint.position);
  }
}

}  // namespace qnav::exploration

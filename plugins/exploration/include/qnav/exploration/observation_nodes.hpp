#pragma once
// The observation layer as the node generators see it: the memory graph's observation nodes
// when the loop builds one (use_memory), else the positions the quadrotor decided from.
// "Each action node is connected to its nearest observation node, where the edge weight is
// defined as the safe A* path length between them."
#include <Eigen/Core>
#include <vector>

#include "qnav/exploration/safe_path_field.hpp"
#include "qnav/types/action_node.hpp"

namespace qnav {
class MemoryGraph;
}

namespace qnav::exploration {

class ObservationNodes {
 public:
  void reset() {
    positions_.clear();
    from_memory_ = false;
  }
  // The current pose at a decision; without a memory graph it becomes an observation node.
  void add(const Eigen::Vector3d& p) {
    here_ = p;
    if (!from_memory_) positions_.push_back(p);
  }
  // Takes the memory graph's observation nodes (ids are indices) for this and later decisions.
  void use_memory(const MemoryGraph& memory);
  const std::vector<Eigen::Vector3d>& positions() const { return positions_; }
  // Sets observation_node (nearest by Euclidean distance) and edge_weight (safe A* length; the
  // node's path_length when that observation node is at the current pose). Unreachable edges
  // get infinity.
  void connect(std::vector<ActionNode>& nodes, const OccupancyMap& map, SafePathField& field) const;

 private:
  std::vector<Eigen::Vector3d> positions_;
  Eigen::Vector3d here_ = Eigen::Vector3d::Zero();
  bool from_memory_ = false;
};

}  // namespace qnav::exploration

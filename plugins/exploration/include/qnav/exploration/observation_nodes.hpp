#pragma once
// The observation layer as the node generators see it until the memory graph exists: the
// positions the quadrotor decided from. "Each action node is connected to its nearest
// observation node, where the edge weight is defined as the safe A* path length between them."
#include <Eigen/Core>
#include <vector>

#include "qnav/exploration/safe_path_field.hpp"
#include "qnav/types/action_node.hpp"

namespace qnav::exploration {

class ObservationNodes {
 public:
  void reset() { positions_.clear(); }
  void add(const Eigen::Vector3d& p) { positions_.push_back(p); }
  const std::vector<Eigen::Vector3d>& positions() const { return positions_; }
  // Sets observation_node (nearest by Euclidean distance) and edge_weight (safe A* length;
  // the node's path_length when that observation node is the current pose, the last one
  // added). Unreachable edges get infinity.
  void connect(std::vector<ActionNode>& nodes, const OccupancyMap& map, SafePathField& field) const;

 private:
  std::vector<Eigen::Vector3d> positions_;
};

}  // namespace qnav::exploration

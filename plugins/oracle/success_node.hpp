#pragma once
// The action node of the oracle node generators: the nearest success pose of the goal instance
// (the end of the true shortest path from `from`), looking at the instance. None when the goal
// cannot be reached from `from`.
#include <optional>

#include "qnav/ground_truth.hpp"
#include "qnav/stages/node_generator.hpp"

namespace qnav::oracle {

inline std::optional<ActionNode> success_node(const GroundTruth& truth, const Eigen::Vector3d& from) {
  const auto path = truth.optimal_path(from);
  if (path.empty()) return std::nullopt;
  ActionNode node;
  node.kind = ActionNode::Kind::shortcut;
  node.viewpoint.position = path.back();
  node.viewpoint.yaw = truth.success_yaw(path.back());
  node.viewpoint.score = 1.0;
  return node;
}

}  // namespace qnav::oracle

#pragma once
#include <Eigen/Core>

namespace qnav {

// A candidate viewpoint V_i: where to fly and which way to look.
struct Viewpoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  double score = 0.0;  // S(V_i) of Eq. 3 (exploration) or Eq. 4 (shortcut)
};

// An action node (paper, "Action Node Set Update"): a viewpoint the policy may pick next.
struct ActionNode {
  enum class Kind { exploration, shortcut };
  Viewpoint viewpoint;
  Kind kind = Kind::exploration;
  double information = 0.0;   // IG_i (exploration: unknown voxels seen) or Cov_i (shortcut: box fraction seen)
  double path_length = -1.0;  // D_i: safe A* length from the current pose, metres (-1: not computed)
  int cluster = -1;           // the frontier cluster (or object) the node was generated for (-1: none)
  int observation_node = -1;  // nearest observation node in the memory graph (-1: none yet)
  double edge_weight = 0.0;   // safe A* path length to that observation node, metres
};

}  // namespace qnav

#pragma once
#include <Eigen/Geometry>

namespace qnav {

// x_t = (p_t, q_t) of the paper's problem definition: world-frame position (z up) and
// orientation of the body. The camera looks along the body x axis.
struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();

  // Heading about the world z axis, in radians (-pi, pi].
  double yaw() const;
  static Pose from_position_yaw(const Eigen::Vector3d& p, double yaw);
};

}  // namespace qnav

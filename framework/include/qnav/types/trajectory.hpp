#pragma once
#include <Eigen/Core>
#include <vector>

namespace qnav {

// One sample of a time-parametrised position + yaw reference.
struct TrajectorySample {
  double t = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  double yaw_rate = 0.0;
};

// A reference the environment's tracking model executes (paper: B-spline + yaw interpolation).
struct Trajectory {
  std::vector<TrajectorySample> samples;  // increasing t
  double duration() const { return samples.empty() ? 0.0 : samples.back().t - samples.front().t; }
  // Polyline length of the sampled positions, in metres.
  double length() const;
};

}  // namespace qnav

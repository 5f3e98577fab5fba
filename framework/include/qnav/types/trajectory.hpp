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
  // Seconds of the reference to fly before the next decision. 0: fly all of it and come to
  // rest at its end (rest-to-rest planners). > 0: hand control back after this long with the
  // drone still moving, so the next plan continues from the current state (the paper's
  // continuous replanning: no stop between decisions).
  double commit_time = 0.0;
  double duration() const { return samples.empty() ? 0.0 : samples.back().t - samples.front().t; }
  // Polyline length of the sampled positions, in metres.
  double length() const;
};

// One sample of what the vehicle flew (its state estimate): for flight records and the
// speed/acceleration-over-time picture.
struct TelemetrySample {
  double t = 0.0;             // seconds since the episode started
  double speed = 0.0;         // |v|, m/s
  double acceleration = 0.0;  // |a|, m/s^2
  double reference_speed = 0.0, reference_acceleration = 0.0;  // of the reference at t
};

}  // namespace qnav

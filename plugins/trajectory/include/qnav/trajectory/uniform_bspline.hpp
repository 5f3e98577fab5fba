#pragma once
// Uniform cubic B-splines, the trajectory representation of the paper's planner (Sec. V.B,
// Eq. 5; FUEL and EGO-Planner use the same): evaluation of position and its derivatives, the
// derivative control points (whose convex hull bounds velocity and acceleration), fitting to
// sampled front-end points with boundary velocity and acceleration, and the feasibility pass
// (time reallocation) that makes the delivered spline satisfy |v| <= v_max and |a| <= a_max.
#include <Eigen/Core>
#include <vector>

namespace qnav {

class UniformBspline {
 public:
  UniformBspline() = default;
  // Control points as rows (N x 3, N >= 4), knot interval `interval` seconds.
  UniformBspline(Eigen::MatrixX3d control_points, double interval);

  // Least-squares fit through `points` sampled every `interval` seconds, with the start and end
  // velocity and acceleration as constraints (FUEL's parameterizeToBspline).
  static UniformBspline fit(const std::vector<Eigen::Vector3d>& points, double interval,
                            const Eigen::Vector3d& start_v, const Eigen::Vector3d& start_a,
                            const Eigen::Vector3d& end_v, const Eigen::Vector3d& end_a);

  double duration() const;  // (N - 3) * interval
  Eigen::Vector3d position(double t) const;      // t in [0, duration()], clamped
  Eigen::Vector3d velocity(double t) const;
  Eigen::Vector3d acceleration(double t) const;
  Eigen::Vector3d jerk(double t) const;

  const Eigen::MatrixX3d& control_points() const { return q_; }
  double interval() const { return ts_; }
  // Control points of the first and second derivative ((N-1) x 3 and (N-2) x 3).
  Eigen::MatrixX3d velocity_points() const;
  Eigen::MatrixX3d acceleration_points() const;

 private:
  Eigen::MatrixX3d q_;
  double ts_ = 0.1;
};

}  // namespace qnav

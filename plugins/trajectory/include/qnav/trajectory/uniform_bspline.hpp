#pragma once
// Uniform cubic B-splines, the trajectory representation of the paper's planner ("Flying to
// Image-Specified Objects: 3D Quadrotor Navigation via Cross-Graph Memory and Viewpoint
// Planning", Sec. V.B, Eq. 5; FUEL and EGO-Planner use the same): evaluation of position and
// its derivatives by the cubic basis matrix, the derivative control points (whose convex hull
// bounds velocity and acceleration), exact speed / acceleration maxima, and fitting to sampled
// front-end points with the boundary state as constraints. The feasibility pass (time
// reallocation) is in bspline_feasibility.hpp.
#include <Eigen/Core>
#include <vector>

namespace qnav {

// The kinematic state at one end of a trajectory.
struct BoundaryState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
};

class UniformBspline {
 public:
  UniformBspline() = default;
  // Control points as rows (N x 3, N >= 4, all finite), knot interval `interval` > 0 seconds.
  // Segment i (t in [i, i+1] * interval, i = 0 .. N-4) is shaped by control points i .. i+3.
  // Throws qnav::Error naming the offending value.
  UniformBspline(Eigen::MatrixX3d control_points, double interval);

  // Least-squares fit through `points` sampled every `interval` seconds (points[k] at time
  // k * interval; FUEL's parameterizeToBspline idea). Unlike FUEL, which solves positions and
  // boundary derivatives together in one least-squares system (so none is met exactly), the
  // start and end position, velocity and acceleration are hard constraints: they fix the first
  // and last three control points in closed form, and only the interior points are fitted in
  // the least-squares sense. Hence position/velocity/acceleration at t = 0 and t = duration()
  // are exact, which the optimiser (fixed first three control points) relies on. points.front()
  // and points.back() are the boundary positions. The spline has points.size() + 2 control
  // points and duration (points.size() - 1) * interval; with 2 or 3 points (fewer than the six
  // control points that six boundary conditions need) the points are first subdivided linearly,
  // so interval() is then interval / 3 or / 2 and the duration is unchanged.
  // Throws qnav::Error for < 2 points, interval <= 0 and NaN / infinite input.
  static UniformBspline fit(const std::vector<Eigen::Vector3d>& points, double interval,
                            const Eigen::Vector3d& start_v, const Eigen::Vector3d& start_a,
                            const Eigen::Vector3d& end_v, const Eigen::Vector3d& end_a);

  // The three control points that give exactly `state` at the start of a spline with knot
  // interval `interval` (rows = control points 0..2). By the symmetry of the basis the same
  // rows, as control points N-3 .. N-1, give `state` at the end.
  static Eigen::Matrix3d boundary_control_points(const BoundaryState& state, double interval);

  bool empty() const { return q_.rows() == 0; }
  int num_segments() const { return static_cast<int>(q_.rows()) - 3; }
  double duration() const;  // (N - 3) * interval
  // t in [0, duration()], clamped outside it.
  Eigen::Vector3d position(double t) const;
  Eigen::Vector3d velocity(double t) const;
  Eigen::Vector3d acceleration(double t) const;
  Eigen::Vector3d jerk(double t) const;  // constant on each segment (right-continuous at knots)
  BoundaryState start_state() const;
  BoundaryState end_state() const;

  const Eigen::MatrixX3d& control_points() const { return q_; }
  double interval() const { return ts_; }
  // Control points of the first and second derivative ((N-1) x 3 and (N-2) x 3): velocity is a
  // quadratic B-spline of the former, acceleration the piecewise-linear interpolant of the latter.
  Eigen::MatrixX3d velocity_points() const;
  Eigen::MatrixX3d acceleration_points() const;

  // Convex-hull bounds: the largest norm among the derivative control points. The curve lies
  // in the convex hull of its control points and the norm is convex, so these bound |v(t)| and
  // |a(t)| from above; for acceleration (piecewise linear) the bound is attained.
  double velocity_hull_bound() const;
  double acceleration_hull_bound() const;
  // Exact maxima over [0, duration()]: per segment |v|^2 is a quartic, maximised at an end or a
  // root of its cubic derivative (isolated between the cubic's own critical points and found by
  // bisection); |a| is maximal at a knot.
  double max_speed() const;
  double max_speed_on_segment(int segment) const;
  double max_acceleration() const;

 private:
  // Segment index and local parameter s in [0, 1] for time t (clamped).
  int locate(double t, double& s) const;

  Eigen::MatrixX3d q_;
  double ts_ = 0.1;
};

}  // namespace qnav

#pragma once
// The B-spline optimisation of the paper's planner ("Flying to Image-Specified Objects: 3D
// Quadrotor Navigation via Cross-Graph Memory and Viewpoint Planning", Sec. V.B, Eq. 5, after
// FUEL's BsplineOptimizer), solved with Ceres: over the free control points of a uniform cubic
// B-spline, minimise
//   J = lambda_j * integral |x'''|^2 dt + lambda_v * integral phi(|x'| - v_max) dt
//     + lambda_a * integral phi(|x''| - a_max) dt + lambda_d * integral phi(d_safe - d(x)) dt
//     [+ lambda_e * |x(T) - x_goal|^2 with a soft end]
// with phi(z) = max(0, z)^2 (hinge penalties). The first three terms are Eq. 5; the distance
// term is FUEL's, here on the curve rather than on control points. The first three control
// points are fixed (they alone give the start position, velocity and acceleration, so those
// stay exact); the last three are fixed too (end state) or free with a soft end-position cost.
//
// The distance input is a callback so that the optimiser needs no map: the planner passes its
// Esdf as  [&esdf](const Eigen::Vector3d& p, Eigen::Vector3d* g) { return esdf.distance(p, g); }
// and tests pass analytic fields. An empty callback drops the distance term.
#include <functional>

#include "qnav/trajectory/uniform_bspline.hpp"

namespace qnav {

// Signed distance to the nearest obstacle at p (metres), and with `gradient` non-null its
// gradient there.
using DistanceQuery = std::function<double(const Eigen::Vector3d& p, Eigen::Vector3d* gradient)>;

struct BsplineCostWeights {
  // The terms are integrals in SI units (jerk^2 s, (m/s)^2 s, (m/s^2)^2 s, m^2 s). Relative
  // sizes chosen on 5 m plans at 0.1-0.15 s knots: the distance term dominates (clearance is
  // safety; a detour in fixed time may need speed the feasibility pass then buys with time),
  // the hinges leave violations of a few percent for the feasibility pass to remove exactly.
  double jerk = 1.0;            // lambda_j
  double velocity = 300.0;      // lambda_v
  double acceleration = 300.0;  // lambda_a
  double distance = 1e5;        // lambda_d
  double end_position = 1e3;    // lambda_e (EndMode::soft_position only)
};

struct BsplineOptimizerOptions {
  enum class EndMode {
    fixed_state,    // the last three control points are fixed: end position, velocity, acceleration exact
    soft_position,  // they are free; lambda_e * |x(T) - x(T)_initial|^2 keeps the end near the goal
  };
  BsplineCostWeights weights;
  double v_max = 2.0, a_max = 2.0;
  double safe_distance = 0.5;    // d_safe: the distance term pushes the curve beyond this, metres
  int samples_per_interval = 4;  // quadrature points per knot interval for the integrals (midpoint rule)
  EndMode end_mode = EndMode::fixed_state;
  int max_iterations = 200;
  // Converged when an iteration lowers J by less than this fraction: 1e-4 halves the iterations
  // of Ceres' 1e-6 on 5 m plans with no measurable change in clearance or smoothness.
  double function_tolerance = 1e-4;
  double max_solver_time = 0.005;  // seconds of wall-clock in the solver (FUEL caps its solver at ~5 ms)
};

// The weighted terms of J (each already multiplied by its lambda).
struct BsplineCostTerms {
  double jerk = 0.0, velocity = 0.0, acceleration = 0.0, distance = 0.0, end_position = 0.0;
  double total() const { return jerk + velocity + acceleration + distance + end_position; }
};

// J for the spline with `control_points` (N x 3, N >= 4) and knot interval `interval`: the jerk
// term exactly per segment (jerk is constant on a segment of a cubic), the others by the
// midpoint rule at options.samples_per_interval points per segment. `end_target` is x_goal of
// the soft end cost (ignored with EndMode::fixed_state). With `gradient` non-null, also dJ/dq
// with respect to every control point (N x 3, fixed points included; the optimiser ignores
// those rows). Zero weights drop terms, which is how a test isolates one term's gradient.
BsplineCostTerms bspline_cost(const Eigen::MatrixX3d& control_points, double interval, const DistanceQuery& distance,
                              const BsplineOptimizerOptions& options, const Eigen::Vector3d& end_target,
                              Eigen::MatrixX3d* gradient = nullptr);

struct BsplineOptimizerReport {
  BsplineCostTerms initial, final;
  double initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0;
  int free_points = 0;      // control points the solver moved
  bool converged = false;   // Ceres reported convergence (not an iteration or time limit)
  double solver_seconds = 0.0;
};

// Optimises `spline` in place (empty `distance`: no distance term). Throws qnav::Error for
// invalid options (v_max, a_max <= 0, samples_per_interval < 1, negative weights). A spline
// with no free control point is left unchanged.
BsplineOptimizerReport optimize_bspline(UniformBspline& spline, const DistanceQuery& distance,
                                        const BsplineOptimizerOptions& options);

}  // namespace qnav

#pragma once
// The B-spline optimisation of the paper's planner (Sec. V.B, Eq. 5, after FUEL's
// BsplineOptimizer), solved with Ceres: over the free control points of a uniform cubic
// B-spline, minimise
//   lambda_j * integral |x'''|^2  +  lambda_v * integral phi(|x'| - v_max)
//   + lambda_a * integral phi(|x''| - a_max)  +  lambda_d * integral phi(d_safe - esdf(x))
// with phi(z) = max(0, z)^2 (hinge penalties), the first three control points fixed by the
// start position, velocity and acceleration and the last three by the end state.
#include <functional>

#include "qnav/trajectory/esdf.hpp"
#include "qnav/trajectory/uniform_bspline.hpp"

namespace qnav {

struct BsplineCostWeights {
  double jerk = 1.0;         // lambda_j
  double velocity = 10.0;    // lambda_v
  double acceleration = 10.0;// lambda_a
  double distance = 10.0;    // lambda_d
};

struct BsplineOptimizerOptions {
  BsplineCostWeights weights;
  double v_max = 2.0, a_max = 2.0;
  double safe_distance = 0.5;   // d_safe: the distance term pushes the curve beyond this, metres
  int samples_per_interval = 4; // quadrature points per knot interval for the integrals
  int max_iterations = 100;
  double max_solver_time = 0.005;  // seconds (FUEL caps its solver at 5 ms)
};

struct BsplineOptimizerReport {
  double initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0;
  bool converged = false;
};

// Optimises `spline` in place (null `esdf`: no distance term).
BsplineOptimizerReport optimize_bspline(UniformBspline& spline, const Esdf* esdf, const BsplineOptimizerOptions& options);

}  // namespace qnav

#pragma once
// The feasibility pass of the paper's planner ("Flying to Image-Specified Objects: 3D Quadrotor
// Navigation via Cross-Graph Memory and Viewpoint Planning", Sec. V.B, after FUEL): the hinge
// terms of Eq. 5 are soft, so after optimisation the delivered spline is checked against
// |v(t)| <= v_max and |a(t)| <= a_max everywhere and, where it fails, time is reallocated
// (FUEL's idea: lengthen the time where the limits are exceeded) while keeping the start
// position, velocity and acceleration exact.
#include "qnav/trajectory/bspline_optimizer.hpp"
#include "qnav/trajectory/uniform_bspline.hpp"

namespace qnav {

struct FeasibilityOptions {
  int max_reallocations = 8;  // re-fit rounds before giving up (the result then says infeasible)
  double margin = 0.03;       // reallocation aims at (1 - margin) of the limits, so rounding cannot violate them
  bool reoptimize = true;     // re-run the optimiser (with the distance term) after each re-fit
  double weight_growth = 10;  // the hinge weights of each re-optimisation grow by this factor per round
  // A re-timing may ask for at most this many times the input spline's segments (+ 64);
  // beyond that the pass stops and says infeasible (knot_limit) instead of fitting a system of
  // that size.
  double max_knot_growth = 20;
};

struct FeasibilityResult {
  bool feasible = false;                // the delivered spline satisfies both limits on all of [0, duration]
  bool start_state_infeasible = false;  // |v(0)| > v_max or |a(0)| > a_max: no spline with this start can be feasible
  int reallocations = 0;                // re-fit rounds done (0: the input was already feasible)
  bool knot_limit = false;              // stopped because a re-timing needed more than max_knot_growth x the knots
  double max_speed = 0.0, max_acceleration = 0.0;  // exact maxima of the delivered spline
  double initial_duration = 0.0, duration = 0.0;   // seconds, before and after
};

// True if |v| <= v_max and |a| <= a_max on the whole spline: accepted at once where the convex
// hull of the derivative control points is inside the limits, otherwise decided by the exact
// per-segment maximum of the speed (the hull is conservative; for acceleration it is exact).
bool is_feasible(const UniformBspline& spline, double v_max, double a_max);

// Makes `spline` satisfy options.v_max / options.a_max (see FeasibilityResult for what is
// guaranteed). `distance` and `options` are those of the optimisation (used when
// feasibility.reoptimize). Throws qnav::Error for invalid options.
FeasibilityResult enforce_feasibility(UniformBspline& spline, const DistanceQuery& distance,
                                      const BsplineOptimizerOptions& options, const FeasibilityOptions& feasibility = {});

}  // namespace qnav

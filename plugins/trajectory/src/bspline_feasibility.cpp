// The feasibility pass (Sec. V.B of "Flying to Image-Specified Objects: 3D Quadrotor Navigation
// via Cross-Graph Memory and Viewpoint Planning"; time reallocation after FUEL).
//
// Why not FUEL's uniform rescaling: lengthening the knot interval of the same control points
// by a factor r slows the whole curve, but it also divides the start velocity by r and the
// start acceleration by r^2, so the plan would no longer continue the drone's current motion.
// Instead the pass keeps the path and re-times it where the limits are exceeded (FUEL's
// "lengthen the time where needed"; on a uniform spline that means more knots there, not a
// longer interval): a new speed profile along the current path is computed as in time-optimal
// path parametrisation (capped by v_max and by the curvature's normal acceleration, with
// bounded tangential acceleration, starting from the exact current start speed), the path is
// sampled at equal steps of the new time, and the samples are re-fitted with the start
// position, velocity and acceleration as hard constraints (UniformBspline::fit), then
// re-optimised with the same cost (so the distance term still holds the path clear). Because
// the new profile begins at the current speed, the re-fit's hard start constraints agree with
// the samples and add no braking transient. Rounds repeat until the exact check passes.
#include "qnav/trajectory/bspline_feasibility.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "qnav/error.hpp"

namespace qnav {

namespace {

void check_limits(double v_max, double a_max) {
  if (!(v_max > 0.0) || !std::isfinite(v_max) || !(a_max > 0.0) || !std::isfinite(a_max)) {
    std::ostringstream os;
    os << "feasibility: v_max and a_max must be finite and > 0, got v_max = " << v_max << ", a_max = " << a_max;
    throw Error(os.str());
  }
}

}  // namespace

bool is_feasible(const UniformBspline& spline, double v_max, double a_max) {
  check_limits(v_max, a_max);
  if (spline.empty()) return true;
  if (spline.acceleration_hull_bound() > a_max) return false;
  if (spline.velocity_hull_bound() <= v_max) return true;
  return spline.max_speed() <= v_max;
}

FeasibilityResult enforce_feasibility(UniformBspline& spline, const DistanceQuery& distance,
                                      const BsplineOptimizerOptions& options, const FeasibilityOptions& fo) {
  const double v_max = options.v_max, a_max = options.a_max;
  check_limits(v_max, a_max);
  if (!(fo.margin >= 0.0 && fo.margin < 0.5)) {
    std::ostringstream os;
    os << "FeasibilityOptions: margin must be in [0, 0.5), got " << fo.margin;
    throw Error(os.str());
  }
  if (!(fo.weight_growth >= 1.0) || !std::isfinite(fo.weight_growth)) {
    std::ostringstream os;
    os << "FeasibilityOptions: weight_growth must be finite and >= 1, got " << fo.weight_growth;
    throw Error(os.str());
  }
  if (!(fo.max_knot_growth >= 1.0) || !std::isfinite(fo.max_knot_growth)) {
    std::ostringstream os;
    os << "FeasibilityOptions: max_knot_growth must be finite and >= 1, got " << fo.max_knot_growth;
    throw Error(os.str());
  }
  if (fo.max_reallocations < 0) {
    std::ostringstream os;
    os << "FeasibilityOptions: max_reallocations must be >= 0, got " << fo.max_reallocations;
    throw Error(os.str());
  }
  if (spline.empty()) throw Error("enforce_feasibility: empty spline");

  FeasibilityResult res;
  res.initial_duration = spline.duration();
  const BoundaryState start = spline.start_state();
  const BoundaryState end = spline.end_state();
  res.start_state_infeasible = start.velocity.norm() > v_max || start.acceleration.norm() > a_max;
  const double nominal_ts = spline.interval();
  const int initial_segments = spline.num_segments();
  const double v_aim = v_max * (1.0 - fo.margin), a_aim = a_max * (1.0 - fo.margin);
  BsplineOptimizerOptions reopt = options;
  reopt.v_max = v_aim;
  reopt.a_max = a_aim;

  for (int round = 0;; ++round) {
    const bool ok = is_feasible(spline, v_max, a_max);
    if (ok || round == fo.max_reallocations) {
      res.feasible = ok;
      break;
    }
    ++res.reallocations;

    // A new speed profile w along the current path, on a fine grid of kSub steps per knot
    // interval: never faster than now, at most v_aim, at most the speed whose normal
    // acceleration (curvature * w^2) is kNormal * a_aim, and changing by at most kTangential *
    // a_aim along the arc (the forward / backward passes of time-optimal path parametrisation),
    // starting from exactly the current start speed. Where w is below the current speed the
    // path is slowed (FUEL's time lengthening, applied where needed and nowhere else); with
    // kNormal^2 + kTangential^2 = 1 the two parts together stay within a_aim.
    constexpr int kSub = 10;
    constexpr double kNormal = 0.8, kTangential = 0.6;
    const int n = spline.num_segments();
    const double ts = spline.interval(), dt = ts / kSub;
    const int G = n * kSub;
    const size_t g = static_cast<size_t>(G) + 1;
    std::vector<Eigen::Vector3d> pos(g);
    std::vector<double> speed(g), w(g), arc(g, 0.0);
    for (size_t j = 0; j < g; ++j) {
      const double t = static_cast<double>(j) * dt;
      pos[j] = spline.position(t);
      const Eigen::Vector3d v = spline.velocity(t), a = spline.acceleration(t);
      speed[j] = v.norm();
      double cap = std::min(v_aim, speed[j]);
      if (speed[j] > 1e-9) {
        const double curvature = v.cross(a).norm() / (speed[j] * speed[j] * speed[j]);
        if (curvature > 0.0) cap = std::min(cap, std::sqrt(kNormal * a_aim / curvature));
      }
      w[j] = cap;
      if (j > 0) arc[j] = (pos[j] - pos[j - 1]).norm();
    }
    const double a_t = kTangential * a_aim;
    w[0] = speed[0];
    for (size_t j = 1; j < g; ++j) w[j] = std::min(w[j], std::sqrt(w[j - 1] * w[j - 1] + 2.0 * a_t * arc[j]));
    for (size_t j = g - 1; j-- > 0;) w[j] = std::min(w[j], std::sqrt(w[j + 1] * w[j + 1] + 2.0 * a_t * arc[j + 1]));
    w[0] = speed[0];  // exact, even where the start cannot brake in time (then the result says infeasible)

    // New time of each grid point: du = ds / w, exact for constant acceleration between grid
    // points (and finite when starting from rest); where the path stands still, the old time.
    std::vector<double> u(g, 0.0);
    for (size_t j = 1; j < g; ++j) {
      const double ws = w[j - 1] + w[j];
      u[j] = u[j - 1] + (ws > 1e-9 ? std::max(2.0 * arc[j] / ws, 0.0) : dt);
    }
    const double U = u.back();
    // Knots at about the nominal interval, shortened so that they divide U (never lengthened,
    // and measured from the nominal interval so that repeated rounds do not compound).
    const double knots = std::ceil(U / nominal_ts - 1e-9);
    if (!std::isfinite(knots) || knots > fo.max_knot_growth * initial_segments + 64) {
      // A sane path never needs this many more knots to be slowed down; a degenerate one does
      // (a seed of a few millimetres fitted over microseconds: its speeds are thousands of m/s
      // and the re-timing asked for tens of thousands of knots, a dense re-fit of gigabytes).
      // Give up (the result says infeasible and the planner falls back) instead.
      res.knot_limit = true;
      res.feasible = false;
      break;
    }
    const int M = std::max(1, static_cast<int>(knots));
    const double new_ts = U / M;

    // The current spline at the new knots' times (u inverted by linear interpolation on the grid).
    std::vector<Eigen::Vector3d> points;
    points.reserve(static_cast<size_t>(M) + 1);
    size_t j = 0;
    for (int k = 0; k <= M; ++k) {
      const double uk = std::min(k * new_ts, U);
      while (j + 2 < g && u[j + 1] < uk) ++j;
      const double du = u[j + 1] - u[j];
      const double f = du > 0.0 ? std::clamp((uk - u[j]) / du, 0.0, 1.0) : 0.0;
      points.push_back(spline.position((static_cast<double>(j) + f) * dt));
    }
    points.front() = start.position;
    points.back() = end.position;
    // The end state re-timed the same way (v / r, a / r^2 with r = old speed / new speed).
    const double end_scale = speed.back() > 1e-9 ? w.back() / speed.back() : 1.0;
    UniformBspline refit = UniformBspline::fit(points, new_ts, start.velocity, start.acceleration, end.velocity * end_scale,
                                               end.acceleration * (end_scale * end_scale));
    if (fo.reoptimize) {
      // The hinges gain weight each round: the re-fitted path is already clear of obstacles,
      // so the distance term only has to hold it there, and where it fights the limits (a
      // start inside d_safe, whose fixed control points no optimisation can move) the limits
      // must win for the rounds to end.
      reopt.weights.velocity *= fo.weight_growth;
      reopt.weights.acceleration *= fo.weight_growth;
      optimize_bspline(refit, distance, reopt);
    }
    spline = std::move(refit);
  }
  res.duration = spline.duration();
  res.max_speed = spline.max_speed();
  res.max_acceleration = spline.max_acceleration();
  return res;
}

}  // namespace qnav

#pragma once
// Kinodynamic hybrid A*, the front end of the paper's trajectory generation (Sec. V.B of "Flying
// to Image-Specified Objects: 3D Quadrotor Navigation via Cross-Graph Memory and Viewpoint
// Planning", after FUEL's KinodynamicAstar): states (position, velocity) expanded by
// constant-acceleration primitives held for a short duration, cost = time-weighted duration +
// integrated squared acceleration, an admissible heuristic from the unconstrained
// double-integrator two-point problem, and an analytic one-shot (the optimal cubic polynomial to
// the goal state) tried from every expanded state near the goal. Its samples seed the uniform
// cubic B-spline that the optimiser refines; when it finds nothing the planner falls back to
// geometric A* (qnav/planning/grid_search.hpp).
//
// Safety is a callback so the caller decides the body radius, margin and whether unknown space
// is blocked (typically body_fits of qnav/planning/map_safety.hpp). It is the expensive part:
// a primitive is checked only when the search pops the state it leads to (most generated states
// are never popped), endpoint first, and the one-shot is checked coarse to fine so that a shot
// through a wall fails after a few calls.
#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <vector>

namespace qnav {

struct KinodynamicOptions {
  double v_max = 2.0, a_max = 2.0;  // per-axis limits of the primitives, the one-shot and every state
  double max_tau = 0.6;             // longest primitive duration, seconds
  int accel_steps = 2;              // per axis accel_steps + 1 accelerations evenly from -a_max to a_max
                                    // (2: {-a_max, 0, a_max}, 27 inputs; 4: FUEL's half-a_max lattice, 125)
  int tau_steps = 2;                // durations max_tau * k / tau_steps, k = 1 .. tau_steps
  double time_weight = 10.0;        // rho: cost = rho * T + integral |a|^2 dt (> 0)
  double heuristic_weight = 5.0;    // lambda_heu >= 0 multiplying the admissible heuristic, as FUEL does:
                                    // > 1 expands far fewer states but the path is no longer cost-optimal
  double resolution = 0.25;         // position cell size of the closed set, metres. Coarser than FUEL's
                                    // 0.1: primitives move 0.1 .. 1.2 m, so finer cells hardly prune and
                                    // the search fills every pocket in front of an obstacle (on the
                                    // bench 0.1 m costs ~15x the expansions; see .cpp)
  double time_resolution = 0.0;     // cells per second of the closed set's optional time dimension;
                                    // 0: position only (the map is static)
  double check_step = 0.05;         // seconds between safety checks at v_max: checked points are at most
                                    // v_max * check_step metres apart along primitives and the one-shot
  double goal_tolerance = 0.3;      // when no one-shot succeeds, a path to the expanded state closest to
                                    // the goal position within this distance is returned (reached = false)
  double shot_distance = 3.0;       // the one-shot is tried from expanded states this close to the goal
  double shot_stretch = 2.0;        // when the optimal-duration one-shot breaks v_max or a_max, durations
                                    // up to this multiple of it are tried (x1.25 steps); 1: FUEL's rule,
                                    // under which, at rho = 10 and a_max = 2, no rest-to-rest shot along
                                    // an axis fits (see .cpp)
  size_t max_expansions = 20000;    // the search gives up after this many expansions (empty result, or
                                    // the goal_tolerance path)
};

// True where the body may be at `p`.
using PositionCheck = std::function<bool(const Eigen::Vector3d& p)>;

struct KinodynamicResult {
  bool reached = false;                     // the path ends at the goal state (by the one-shot)
  std::vector<Eigen::Vector3d> positions;   // at t = k * sample_dt, k = 0 .. N: first the start, last the end
  std::vector<Eigen::Vector3d> velocities;  // same samples; the first is the start velocity
  std::vector<Eigen::Vector3d> accelerations;  // same samples (the input of the piece that starts there)
  double sample_dt = 0.0;                   // step used: duration / ceil(duration / requested step)
  double duration = 0.0;                    // seconds
  double cost = 0.0;                        // rho * duration + integral |a|^2 dt along the path
  size_t expansions = 0;                    // states expanded (also filled when nothing was found)
  size_t safety_checks = 0;                 // calls of the safety callback

  bool empty() const { return positions.empty(); }
};

// Searches from (start_p, start_v) to (goal_p, goal_v) and samples the path every `sample_dt`
// (> 0) seconds or slightly less. `start_a` (clamped to a_max) is offered as one more input of
// the first primitive, so the path may continue the acceleration the vehicle has. A start
// velocity beyond v_max is accepted (the first primitives must bring it within the limit).
// An empty result (positions empty) means no path: the start or goal is unsafe, an input is
// not finite, the goal velocity exceeds v_max, the goal is unreachable or max_expansions ran
// out; the caller falls back to geometric A*. Throws qnav::Error naming the option for invalid
// options (v_max <= 0, ...), a non-positive sample_dt or an empty callback.
KinodynamicResult kinodynamic_astar(const Eigen::Vector3d& start_p, const Eigen::Vector3d& start_v,
                                    const Eigen::Vector3d& start_a, const Eigen::Vector3d& goal_p,
                                    const Eigen::Vector3d& goal_v, const PositionCheck& safe,
                                    const KinodynamicOptions& options, double sample_dt);

// The optimum of the unconstrained double-integrator two-point problem: the minimum over T > 0
// and controls of rho * T + integral_0^T |a|^2 dt from (p0, v0) to (p1, v1). For fixed T the
// best control is the cubic polynomial; its cost is rho T + c1 / T + c2 / T^2 + c3 / T^3 and the
// best T is a positive root of a quartic. It is the search's heuristic (times
// heuristic_weight): no constrained path costs less, so it is admissible.
struct DoubleIntegratorOptimum {
  double cost = 0.0;
  double duration = 0.0;  // the optimal T (0 when already at the goal state)
};
DoubleIntegratorOptimum double_integrator_optimum(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                                                  const Eigen::Vector3d& p1, const Eigen::Vector3d& v1,
                                                  double time_weight);
// rho * T + integral |a|^2 of the cubic polynomial from (p0, v0) to (p1, v1) in exactly T > 0
// seconds: the cost of a one-shot of that duration.
double double_integrator_cost(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& p1,
                              const Eigen::Vector3d& v1, double duration, double time_weight);

}  // namespace qnav

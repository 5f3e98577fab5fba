#pragma once
// Kinodynamic hybrid A*, the front end of the paper's trajectory generation (Sec. V.B, after
// FUEL's KinodynamicAstar): states (position, velocity) expanded by constant-acceleration
// primitives held for a short duration, cost = time-weighted duration + integrated squared
// acceleration, an admissible heuristic from the minimum-time double-integrator problem, and an
// analytic one-shot (the optimal cubic polynomial to the goal state) tried from every expanded
// state near the goal. Safety is a callback so the caller decides the body radius, margin and
// whether unknown space is blocked.
#include <Eigen/Core>
#include <functional>
#include <vector>

namespace qnav {

struct KinodynamicOptions {
  double v_max = 2.0, a_max = 2.0;    // per-axis limits of the primitives and of accepted states
  double max_tau = 0.6;               // primitive duration, seconds
  int accel_steps = 2;                // per axis: accelerations -a_max .. a_max in accel_steps + 1 values... see .cpp
  double time_weight = 10.0;          // rho: cost = rho * T + integral |a|^2
  double heuristic_weight = 5.0;      // lambda_heu (inflates the admissible heuristic, as FUEL does)
  double resolution = 0.1;            // position cell size of the closed set, metres
  double time_resolution = 0.8;       // inverse time cell size
  double check_step = 0.05;           // seconds between safety checks along a primitive
  double goal_tolerance = 0.3;        // try the one-shot within this distance... (see .cpp)
  double shot_distance = 3.0;         // one-shot is tried from states closer than this to the goal
  size_t max_expansions = 20000;
};

// True where the body may be at `p`.
using PositionCheck = std::function<bool(const Eigen::Vector3d& p)>;

struct KinodynamicResult {
  bool reached = false;                 // the path ends at the goal state
  std::vector<Eigen::Vector3d> positions;   // sampled every `sample_dt` seconds from the start state
  std::vector<Eigen::Vector3d> velocities;  // same samples
  double sample_dt = 0.0;
  double duration = 0.0;                // seconds
  size_t expansions = 0;
};

// Searches from (start_p, start_v) to (goal_p, goal_v) and samples the path every `sample_dt`.
// An empty result (positions empty) means no path: the caller falls back to geometric A*.
KinodynamicResult kinodynamic_astar(const Eigen::Vector3d& start_p, const Eigen::Vector3d& start_v,
                                    const Eigen::Vector3d& start_a, const Eigen::Vector3d& goal_p,
                                    const Eigen::Vector3d& goal_v, const PositionCheck& safe,
                                    const KinodynamicOptions& options, double sample_dt);

}  // namespace qnav

#pragma once
// The geometric route both map-based planners start from (astar_follower flies it; bspline takes
// its local target from it): safe A* on the online occupancy map, shortened by line of sight,
// with the partial-progress rule for nodes that cannot be reached yet, and the parameters and
// body-safety settings the planners share.
#include <vector>

#include "qnav/config/params.hpp"
#include "qnav/planning/map_safety.hpp"

namespace qnav {

struct Settings;

// margin, unknown_is_free, min_height, max_height, floor_z, partial_min_progress, max_expansions.
ParamList route_params();

struct RouteOptions {
  MapSafety safety;                   // start is set per call
  size_t max_expansions = 200000;
  double partial_min_progress = 0.5;  // 0: an unreachable node gives no route
  // Leaving a tight start: within escape_radius of the start a cell also passes when the bare
  // body (escape_clearance, the body radius: no mapped surface touched) fits there. A drone that
  // new observations or its start put nearer than radius + margin to something is not stuck in
  // a pocket of one cell (0: off). bspline lets its reference leave a tight start within the
  // same radius (never nearer to an obstacle than the start, by the ESDF).
  double escape_radius = 0.5;
  double escape_clearance = 0.2;
};
// The options from route_params() values; the body radius is agent.body_radius + margin.
RouteOptions route_options(const Params& params, const Settings& settings);

struct Route {
  std::vector<Eigen::Vector3d> path;  // start ... goal (or the reachable cell nearest to it); empty: none
  bool reached = false;               // the path ends at the goal
};

// Safe A* from `start` to `goal`. When the goal is unreachable, the route to the reachable cell
// nearest to it, if that brings the drone partial_min_progress closer; otherwise none.
Route geometric_route(const OccupancyMap& map, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                      const RouteOptions& options);

// The first `horizon` metres of a polyline (all of it when shorter); `cut` says whether it was
// shortened. Receding horizon: the drone flies that far, then decides again.
std::vector<Eigen::Vector3d> path_prefix(const std::vector<Eigen::Vector3d>& path, double horizon, bool* cut = nullptr);

}  // namespace qnav

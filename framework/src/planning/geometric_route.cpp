#include "qnav/planning/geometric_route.hpp"

#include <algorithm>

#include "qnav/config/settings.hpp"

namespace qnav {

ParamList route_params() {
  return {
      param<double>("margin", 0.05,
                    "extra clearance over the body radius, m, from the boxes of occupied (and unknown) voxels").range(0.0, 2.0),
      param<bool>("unknown_is_free", false, "plan through unknown space (optimistic)"),
      param<double>("min_height", 0.3, "lowest flying height, m above floor_z").range(0.0, 10),
      param<double>("max_height", 2.4, "highest flying height, m above floor_z").range(0.1, 10),
      param<double>("floor_z", 0.0, "floor height of the scene, m"),
      param<double>("partial_min_progress", 0.5,
                    "when the goal is unreachable, fly to the reachable cell nearest to it if that brings the drone "
                    "this much closer, m (0: never)")
          .range(0.0, 100),
      param<int>("max_expansions", 200000, "A* gives up after this many expansions").range(100, 100000000),
  };
}

RouteOptions route_options(const Params& p, const Settings& settings) {
  RouteOptions o;
  o.safety.radius = settings.agent.body_radius + p.get_double("margin");
  o.safety.unknown_is_free = p.get<bool>("unknown_is_free");
  o.safety.min_z = p.get_double("floor_z") + p.get_double("min_height");
  o.safety.max_z = p.get_double("floor_z") + p.get_double("max_height");
  o.max_expansions = static_cast<size_t>(p.get_int("max_expansions"));
  o.escape_clearance = settings.agent.body_radius;
  o.partial_min_progress = p.get_double("partial_min_progress");
  return o;
}

Route geometric_route(const OccupancyMap& map, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                      const RouteOptions& options) {
  MapSafety safety = options.safety;
  safety.start = start;
  const GridShape grid = planning_grid(map, start, goal, 1.0);
  const Passable fits = map_passable(map, grid, safety);
  MapSafety bare = safety;
  bare.radius = std::min(safety.radius, options.escape_clearance);
  const double escape2 = options.escape_radius * options.escape_radius;
  const Passable passable = [&](const Eigen::Vector3i& c) {
    if (fits(c)) return true;
    const Eigen::Vector3d p = grid.center(c);
    return options.escape_radius > 0 && (p - start).squaredNorm() <= escape2 && body_fits(map, p, bare);
  };
  const AStarResult result = astar(grid, grid.cell_of(start), grid.cell_of(goal), passable, options.max_expansions,
                                   options.partial_min_progress > 0);
  Route route;
  if (result.cells.empty()) return route;
  if (!result.reached &&
      (goal - start).norm() - (goal - grid.center(result.cells.back())).norm() < options.partial_min_progress)
    return route;
  route.path = shortcut_path(grid, result.cells, passable);
  route.path.front() = start;
  if (result.reached) route.path.back() = goal;
  route.reached = result.reached;
  return route;
}

std::vector<Eigen::Vector3d> path_prefix(const std::vector<Eigen::Vector3d>& path, double horizon, bool* cut) {
  if (cut) *cut = false;
  if (path.empty()) return {};
  std::vector<Eigen::Vector3d> out{path.front()};
  double travelled = 0;
  for (size_t i = 1; i < path.size(); ++i) {
    const double seg = (path[i] - path[i - 1]).norm();
    if (travelled + seg > horizon) {
      out.push_back(path[i - 1] + (path[i] - path[i - 1]) * ((horizon - travelled) / seg));
      if (cut) *cut = true;
      break;
    }
    travelled += seg;
    out.push_back(path[i]);
  }
  return out;
}

}  // namespace qnav

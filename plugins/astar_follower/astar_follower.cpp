// trajectory_planner "astar_follower": 26-connected A* on the online occupancy map (the body
// sphere must fit in known free space; unknown space only next to the drone's own position),
// the path shortened by line-of-sight checks, cut to a horizon so the drone re-decides with
// fresh observations, and time-parametrised under the velocity, acceleration and yaw-rate
// limits with the yaw interpolated to the viewpoint's yaw. The simple path follower of the
// frontier baseline; the paper's hybrid A* + B-spline planner replaces it.
#include "qnav/config/settings.hpp"
#include "qnav/planning/map_safety.hpp"
#include "qnav/planning/time_parametrization.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/occupancy_map.hpp"
#include "qnav/stages/trajectory_planner.hpp"

namespace {

class AStarFollower final : public qnav::TrajectoryPlanner {
 public:
  static qnav::ParamList parameters() {
    return {
        qnav::param<double>("margin", 0.1, "extra clearance over the body radius, m").range(0.0, 2.0),
        qnav::param<double>("horizon", 3.0, "fly at most this far along the path per decision, m").range(0.2, 100),
        qnav::param<int>("max_expansions", 200000, "A* gives up after this many expansions").range(100, 100000000),
        qnav::param<bool>("unknown_is_free", false, "plan through unknown space (optimistic)"),
        qnav::param<double>("partial_min_progress", 0.5,
                            "when the goal is unreachable, fly to the reachable cell nearest to it if that brings "
                            "the drone this much closer, m (0: never)")
            .range(0.0, 100),
        qnav::param<double>("corner_speed", 0.4, "speed through a 90 degree corner, m/s").range(0.05, 10),
        qnav::param<double>("min_height", 0.3, "lowest flying height, m above floor_z").range(0.0, 10),
        qnav::param<double>("max_height", 2.4, "highest flying height, m above floor_z").range(0.1, 10),
        qnav::param<double>("floor_z", 0.0, "floor height of the scene, m"),
    };
  }

  AStarFollower(const qnav::Params& p, const qnav::PluginContext& ctx)
      : horizon_(p.get_double("horizon")),
        max_expansions_(static_cast<size_t>(p.get_int("max_expansions"))),
        partial_progress_(p.get_double("partial_min_progress")) {
    safety_.radius = ctx.settings->agent.body_radius + p.get_double("margin");
    safety_.unknown_is_free = p.get<bool>("unknown_is_free");
    safety_.min_z = p.get_double("floor_z") + p.get_double("min_height");
    safety_.max_z = p.get_double("floor_z") + p.get_double("max_height");
    timing_.v_max = ctx.settings->agent.v_max;
    timing_.a_max = ctx.settings->agent.a_max;
    timing_.yaw_rate_max = ctx.settings->agent.yaw_rate_max_deg * M_PI / 180.0;
    timing_.corner_speed = p.get_double("corner_speed");
  }

  qnav::Trajectory plan(const qnav::PlannerInput& in) override {
    if (!in.map) return {};
    const Eigen::Vector3d start = in.start.position, goal = in.goal.position;
    qnav::MapSafety safety = safety_;
    safety.start = start;
    const qnav::GridShape grid = qnav::planning_grid(*in.map, start, goal, 1.0);
    const qnav::Passable passable = qnav::map_passable(*in.map, grid, safety);
    const auto result =
        qnav::astar(grid, grid.cell_of(start), grid.cell_of(goal), passable, max_expansions_, partial_progress_ > 0);
    if (result.cells.empty()) return {};
    if (!result.reached &&
        (goal - start).norm() - (goal - grid.center(result.cells.back())).norm() < partial_progress_)
      return {};
    std::vector<Eigen::Vector3d> path = qnav::shortcut_path(grid, result.cells, passable);
    path.front() = start;
    if (result.reached) path.back() = goal;
    // Receding horizon: fly the first `horizon` metres, then decide again.
    std::vector<Eigen::Vector3d> cut{path.front()};
    double travelled = 0;
    for (size_t i = 1; i < path.size(); ++i) {
      const double seg = (path[i] - path[i - 1]).norm();
      if (travelled + seg > horizon_) {
        cut.push_back(path[i - 1] + (path[i] - path[i - 1]) * ((horizon_ - travelled) / seg));
        break;
      }
      travelled += seg;
      cut.push_back(path[i]);
    }
    return qnav::time_parametrize(cut, in.start.yaw(), in.goal.yaw, timing_);
  }

 private:
  double horizon_;
  size_t max_expansions_;
  double partial_progress_;
  qnav::MapSafety safety_;
  qnav::TimeParametrizationOptions timing_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::TrajectoryPlanner, AStarFollower, "astar_follower",
                     "A* on the occupancy map, line-of-sight shortcuts, horizon cut, time-parametrised")

// trajectory_planner "astar_follower": 26-connected A* on the online occupancy map (the body
// sphere must fit in known free space; unknown space only next to the drone's own position),
// the path shortened by line-of-sight checks, cut to a horizon so the drone re-decides with
// fresh observations, and time-parametrised under the velocity, acceleration and yaw-rate
// limits with the yaw interpolated to the viewpoint's yaw. The simple path follower of the
// frontier baseline; the paper's hybrid A* + B-spline planner replaces it.
#include "qnav/config/settings.hpp"
#include "qnav/planning/geometric_route.hpp"
#include "qnav/planning/time_parametrization.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/occupancy_map.hpp"
#include "qnav/stages/trajectory_planner.hpp"

namespace {

class AStarFollower final : public qnav::TrajectoryPlanner {
 public:
  static qnav::ParamList parameters() {
    qnav::ParamList p = qnav::route_params();
    p.push_back(qnav::param<double>("horizon", 3.0, "fly at most this far along the path per decision, m").range(0.2, 100));
    p.push_back(qnav::param<double>("corner_speed", 0.4, "speed through a 90 degree corner, m/s").range(0.05, 10));
    return p;
  }

  AStarFollower(const qnav::Params& p, const qnav::PluginContext& ctx)
      : horizon_(p.get_double("horizon")), route_(qnav::route_options(p, *ctx.settings)) {
    timing_.v_max = ctx.settings->agent.v_max;
    timing_.a_max = ctx.settings->agent.a_max;
    timing_.yaw_rate_max = ctx.settings->agent.yaw_rate_max_deg * M_PI / 180.0;
    timing_.corner_speed = p.get_double("corner_speed");
  }

  qnav::Trajectory plan(const qnav::PlannerInput& in) override {
    if (!in.map) return {};
    const qnav::Route route = qnav::geometric_route(*in.map, in.start.position, in.goal.position, route_);
    if (route.path.empty()) return {};
    return qnav::time_parametrize(qnav::path_prefix(route.path, horizon_), in.start.yaw(), in.goal.yaw, timing_);
  }

 private:
  double horizon_;
  qnav::RouteOptions route_;
  qnav::TimeParametrizationOptions timing_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::TrajectoryPlanner, AStarFollower, "astar_follower",
                     "A* on the occupancy map, line-of-sight shortcuts, horizon cut, time-parametrised")

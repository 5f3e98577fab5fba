// trajectory_planner "astar_follower": 26-connected A* on the online occupancy map (the body
// sphere must fit in known free space; unknown space only next to the drone's own position),
// the path shortened by line-of-sight checks, cut to a horizon so the drone re-decides with
// fresh observations, and time-parametrised under the velocity, acceleration and yaw-rate
// limits with the yaw interpolated to the viewpoint's yaw. The simple path follower of the
// frontier baseline; the paper's hybrid A* + B-spline planner replaces it.
//
// `yaw: look_at` ends a cut flight looking at what the viewpoint is meant to see (the point
// look_at_distance ahead of it along its yaw) instead of at the viewpoint's yaw itself: far
// from the viewpoint that is about the direction of travel, at the viewpoint it is the
// viewpoint's yaw. With `yaw: node` (the default) a flight cut 5 m short of its viewpoint
// already turns the camera to the viewpoint's yaw, which from there may face a wall.
#include <cmath>
#include <string>
#include <vector>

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
    p.push_back(qnav::param<std::string>("yaw", "node",
                                         "yaw at the end of each flight: node (the viewpoint's yaw) or look_at (towards the "
                                         "point look_at_distance ahead of the viewpoint along its yaw)")
                    .one_of({"node", "look_at"}));
    p.push_back(qnav::param<double>("look_at_distance", 2.0, "(yaw: look_at) how far ahead of the viewpoint the camera looks, m")
                    .range(0.1, 20));
    return p;
  }

  AStarFollower(const qnav::Params& p, const qnav::PluginContext& ctx)
      : horizon_(p.get_double("horizon")),
        look_at_(p.get<std::string>("yaw") == "look_at"),
        look_at_distance_(p.get_double("look_at_distance")),
        route_(qnav::route_options(p, *ctx.settings)) {
    timing_.v_max = ctx.settings->agent.v_max;
    timing_.a_max = ctx.settings->agent.a_max;
    timing_.yaw_rate_max = ctx.settings->agent.yaw_rate_max_deg * M_PI / 180.0;
    timing_.corner_speed = p.get_double("corner_speed");
  }

  qnav::Trajectory plan(const qnav::PlannerInput& in) override {
    if (!in.map) return {};
    const qnav::Route route = qnav::geometric_route(*in.map, in.start.position, in.goal.position, route_);
    if (route.path.empty()) return {};
    const std::vector<Eigen::Vector3d> flight = qnav::path_prefix(route.path, horizon_);
    return qnav::time_parametrize(flight, in.start.yaw(), end_yaw(flight.back(), in.goal), timing_);
  }

 private:
  double end_yaw(const Eigen::Vector3d& end, const qnav::Viewpoint& goal) const {
    if (!look_at_) return goal.yaw;
    const Eigen::Vector3d target =
        goal.position + look_at_distance_ * Eigen::Vector3d(std::cos(goal.yaw), std::sin(goal.yaw), 0.0);
    const Eigen::Vector2d d = (target - end).head<2>();
    return d.norm() > 1e-6 ? std::atan2(d.y(), d.x()) : goal.yaw;
  }

  double horizon_;
  bool look_at_;
  double look_at_distance_;
  qnav::RouteOptions route_;
  qnav::TimeParametrizationOptions timing_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::TrajectoryPlanner, AStarFollower, "astar_follower",
                     "A* on the occupancy map, line-of-sight shortcuts, horizon cut, time-parametrised")

// trajectory_planner "direct_velocity": Table II's "w/o Trajectory Planner" ablation of "Flying
// to Image-Specified Objects: 3D Quadrotor Navigation via Cross-Graph Memory and Viewpoint
// Planning" ("the policy network directly outputs velocity and yaw-rate commands without using
// the trajectory planner"). The selected node becomes one velocity + yaw-rate command held for
// one control period: straight at the node's position at up to v_max (slower when the node is
// nearer than a period's flight), turning towards the node's yaw at up to the yaw-rate limit.
// No search, no optimisation, no map: the vehicle's tracking model and its limits are all that
// shape the flight, which is what the ablation measures (the paper reports far more collisions).
#include <algorithm>
#include <cmath>

#include "qnav/config/settings.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/trajectory_planner.hpp"

namespace {

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

class DirectVelocity final : public qnav::TrajectoryPlanner {
 public:
  static qnav::ParamList parameters() {
    return {
        qnav::param<double>("control_period", 0.5, "seconds each velocity + yaw-rate command is held").range(0.05, 10),
        qnav::param<double>("sample_period", 0.05, "seconds between samples of the command's reference").range(0.005, 1),
    };
  }

  DirectVelocity(const qnav::Params& p, const qnav::PluginContext& ctx)
      : period_(p.get_double("control_period")), dt_(p.get_double("sample_period")) {
    v_max_ = ctx.settings->agent.v_max;
    yaw_rate_max_ = ctx.settings->agent.yaw_rate_max_deg * M_PI / 180.0;
  }

  qnav::Trajectory plan(const qnav::PlannerInput& in) override {
    const Eigen::Vector3d p0 = in.start.position;
    const Eigen::Vector3d to_goal = in.goal.position - p0;
    const double dist = to_goal.norm();
    // The command: reach the node within one period if it is that close, else fly at v_max.
    const Eigen::Vector3d v = dist > 1e-9 ? Eigen::Vector3d(to_goal * (std::min(v_max_, dist / period_) / dist))
                                          : Eigen::Vector3d::Zero();
    const double yaw0 = in.start.yaw();
    // A node the drone is already at gives no command: the loop then offers the policy the
    // other nodes (holding a zero command would spend the decision budget hovering).
    if (dist < 0.05 && std::abs(wrap(in.goal.yaw - yaw0)) < 0.02) return {};
    const double yaw_rate = std::clamp(wrap(in.goal.yaw - yaw0) / period_, -yaw_rate_max_, yaw_rate_max_);
    qnav::Trajectory t;
    const int n = std::max(1, static_cast<int>(std::ceil(period_ / dt_ - 1e-9)));
    for (int i = 0; i <= n; ++i) {
      qnav::TrajectorySample s;
      s.t = period_ * i / n;
      s.position = p0 + v * s.t;
      s.velocity = v;
      s.yaw = wrap(yaw0 + yaw_rate * s.t);
      s.yaw_rate = yaw_rate;
      t.samples.push_back(s);
    }
    t.commit_time = period_;  // held for one control period, then the policy commands again
    return t;
  }

 private:
  double period_, dt_;
  double v_max_ = 2.0, yaw_rate_max_ = M_PI / 2;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::TrajectoryPlanner, DirectVelocity, "direct_velocity",
                     "Table II w/o Trajectory Planner: the node as a velocity + yaw-rate command held one control period")

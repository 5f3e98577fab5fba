// trajectory_planner "oracle_path" (oracle): the true shortest collision-free path (the one
// that defines L) to the goal's success region, time-parametrised under the velocity and
// acceleration limits, with the yaw turning towards the goal instance on the way.
#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/planning/time_parametrization.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/trajectory_planner.hpp"

namespace {

class OraclePath final : public qnav::TrajectoryPlanner {
 public:
  static qnav::ParamList parameters() {
    return {qnav::param<double>("corner_speed", 0.6, "speed through a 90 degree corner, m/s").range(0.05, 10)};
  }
  OraclePath(const qnav::Params& p, const qnav::PluginContext& ctx) : truth_(ctx.ground_truth) {
    if (!truth_) throw qnav::Error("oracle_path needs an environment with ground truth");
    opt_.v_max = ctx.settings->agent.v_max;
    opt_.a_max = ctx.settings->agent.a_max;
    opt_.yaw_rate_max = ctx.settings->agent.yaw_rate_max_deg * M_PI / 180.0;
    opt_.corner_speed = p.get_double("corner_speed");
  }
  qnav::Trajectory plan(const qnav::PlannerInput& in) override {
    const auto path = truth_->optimal_path(in.start.position);
    if (path.size() < 2) {
      // Already at the success pose: only turn to face the instance.
      std::vector<Eigen::Vector3d> here{in.start.position, in.start.position};
      return qnav::time_parametrize(here, in.start.yaw(), in.goal.yaw, opt_);
    }
    return qnav::time_parametrize(path, in.start.yaw(), in.goal.yaw, opt_);
  }

 private:
  const qnav::GroundTruth* truth_;
  qnav::TimeParametrizationOptions opt_;
};

}  // namespace

QNAV_REGISTER_ORACLE_PLUGIN(qnav::TrajectoryPlanner, OraclePath, "oracle_path",
                            "oracle: follow the true shortest path to the success region")

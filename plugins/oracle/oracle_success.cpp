// stop_criterion "oracle_success" (oracle): stop exactly when the evaluator would count a
// success: within the success distance of the goal instance with the instance in view.
#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/stop_criterion.hpp"

namespace {

class OracleSuccess final : public qnav::StopCriterion {
 public:
  static qnav::ParamList parameters() { return {}; }
  OracleSuccess(const qnav::Params&, const qnav::PluginContext& ctx)
      : truth_(ctx.ground_truth), success_distance_(ctx.settings->task.success_distance) {
    if (!truth_) throw qnav::Error("oracle_success needs an environment with ground truth");
  }
  void reset(const qnav::ImageRGB&) override {}
  qnav::StopDecision decide(const qnav::Observation& o) override {
    const int goal = truth_->goal_instance();
    const double d = truth_->distance_to_instance(goal, o.pose.position);
    qnav::StopDecision s;
    if (d > success_distance_) {
      s.reason = "goal " + std::to_string(d) + " m away";
      return s;
    }
    const int px = truth_->visible_pixels(goal, o.pose);
    s.stop = px >= truth_->min_visible_pixels();
    s.confidence = px;
    s.reason = std::to_string(px) + " goal pixels at " + std::to_string(d) + " m";
    return s;
  }

 private:
  const qnav::GroundTruth* truth_;
  double success_distance_;
};

}  // namespace

QNAV_REGISTER_ORACLE_PLUGIN(qnav::StopCriterion, OracleSuccess, "oracle_success",
                            "oracle: stop when within the success distance with the goal in view")

// stop_criterion "oracle_success" (oracle): stop exactly when the evaluator would count a
// success: within the success distance of the goal instance with the instance in view. Both
// call qnav::judge_success, so the two cannot drift apart.
#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/evaluation/success.hpp"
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
  // Stops exactly when stopping here would be judged a success.
  qnav::StopDecision decide(const qnav::StopInput& input) override {
    const qnav::Observation& o = *input.observation;
    const qnav::SuccessJudgement j =
        qnav::judge_success(*truth_, truth_->goal_instance(), o.pose, /*stopped=*/true, success_distance_);
    qnav::StopDecision s;
    s.stop = j.success;
    s.confidence = j.visible_pixels;
    s.reason = j.reason;
    return s;
  }

 private:
  const qnav::GroundTruth* truth_;
  double success_distance_;
};

}  // namespace

QNAV_REGISTER_ORACLE_PLUGIN(qnav::StopCriterion, OracleSuccess, "oracle_success",
                            "oracle: stop when within the success distance with the goal in view")

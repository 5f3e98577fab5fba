// stop_criterion "step_budget": stop after a fixed number of decisions, or earlier once the
// view has stayed almost unchanged for `patience` decisions (the drone is hovering in place).
#include <cmath>
#include <cstdlib>

#include <qnav/plugin/register.hpp>
#include <qnav/stages/stop_criterion.hpp>

namespace {

class StepBudgetStop final : public qnav::StopCriterion {
 public:
  // Declared parameters: checked against the YAML and printed by `qnav plugins --describe`.
  static qnav::ParamList parameters() {
    return {
        qnav::param<int>("max_decisions", 100, "stop after this many decisions").range(1, 100000),
        qnav::param<int>("patience", 0, "also stop after this many near-identical views (0: off)").at_least(0),
        qnav::param<double>("still_threshold", 2.0, "mean absolute RGB change that counts as unchanged")
            .range(0.0, 255.0),
    };
  }

  StepBudgetStop(const qnav::Params& params, const qnav::PluginContext& /*context*/)
      : max_decisions_(params.get_int("max_decisions")),
        patience_(params.get_int("patience")),
        still_threshold_(params.get_double("still_threshold")) {}

  void reset(const qnav::ImageRGB& /*goal_image*/) override {
    decisions_ = 0;
    still_ = 0;
    last_ = qnav::ImageRGB();
  }

  qnav::StopDecision decide(const qnav::StopInput& input) override {
    const qnav::Observation& observation = *input.observation;
    ++decisions_;
    if (!last_.empty() && last_.data.size() == observation.rgb.data.size()) {
      double change = 0.0;
      for (size_t i = 0; i < last_.data.size(); ++i) change += std::abs(last_.data[i] - observation.rgb.data[i]);
      change /= static_cast<double>(last_.data.size());
      still_ = change < still_threshold_ ? still_ + 1 : 0;
    }
    last_ = observation.rgb;

    qnav::StopDecision decision;
    decision.confidence = static_cast<double>(decisions_) / max_decisions_;
    if (decisions_ >= max_decisions_) {
      decision.stop = true;
      decision.reason = "decision budget spent";
    } else if (patience_ > 0 && still_ >= patience_) {
      decision.stop = true;
      decision.reason = "view unchanged for " + std::to_string(still_) + " decisions";
    }
    return decision;
  }

 private:
  int max_decisions_;
  int patience_;
  double still_threshold_;
  int decisions_ = 0;
  int still_ = 0;
  qnav::ImageRGB last_;
};

}  // namespace

// One line registers the class as stop_criterion type "step_budget".
QNAV_REGISTER_PLUGIN(qnav::StopCriterion, StepBudgetStop, "step_budget",
                     "stop after a decision budget, or when the view stops changing")

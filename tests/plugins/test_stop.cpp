// Test doubles for the registry tests (never installed, never in the product's plugin folder).
#include "qnav/plugin/register.hpp"
#include "qnav/stages/feature_matcher.hpp"
#include "qnav/stages/stop_criterion.hpp"

namespace {

// Reports a fixed match count, so tests can see which nested parameters reached it.
class ConstantMatcher final : public qnav::FeatureMatcher {
 public:
  static qnav::ParamList parameters() {
    return {qnav::param<int>("inliers", 7, "inlier count to report").range(0, 1000)};
  }
  ConstantMatcher(const qnav::Params& p, const qnav::PluginContext&) : inliers_(p.get_int("inliers")) {}
  qnav::MatchResult match(const qnav::ImageRGB&, const qnav::ImageRGB&) override {
    qnav::MatchResult r;
    r.inliers = r.matches = inliers_;
    return r;
  }

 private:
  int inliers_;
};

// Stops after `threshold` decisions, or at once when the nested matcher reports enough inliers.
class CountingStop final : public qnav::StopCriterion {
 public:
  static qnav::ParamList parameters() {
    return {
        qnav::required_param<int>("threshold", "decisions before stopping").range(1, 100),
        qnav::param<double>("gain", 1.0, "scales the confidence").range(0.0, 10.0),
        qnav::param<std::string>("mode", "count", "what to count").one_of({"count", "match"}),
        qnav::param<std::vector<double>>("weights", std::vector<double>{0.5, 0.5}, "a list").range(0, 1),
        qnav::param<bool>("verbose", false, "a flag"),
        qnav::plugin_param<qnav::FeatureMatcher>("matcher", "constant", "nested matcher"),
    };
  }
  CountingStop(const qnav::Params& p, const qnav::PluginContext& ctx)
      : threshold_(p.get_int("threshold")),
        gain_(p.get_double("gain")),
        match_mode_(p.get<std::string>("mode") == "match"),
        matcher_(ctx.create<qnav::FeatureMatcher>(p.get<qnav::StageConfig>("matcher"))) {
    if (p.get<std::vector<double>>("weights").size() > 4) throw std::invalid_argument("at most 4 weights");
  }
  void reset(const qnav::ImageRGB&) override { count_ = 0; }
  qnav::StopDecision decide(const qnav::StopInput& input) override {
    const qnav::Observation& o = *input.observation;
    qnav::StopDecision d;
    ++count_;
    const int value = match_mode_ ? matcher_->match(o.rgb, o.rgb).inliers : count_;
    d.stop = value >= threshold_;
    d.confidence = gain_ * value;
    return d;
  }

 private:
  int threshold_;
  double gain_;
  bool match_mode_;
  std::unique_ptr<qnav::FeatureMatcher> matcher_;
  int count_ = 0;
};

// Stops exactly when it was handed ground truth (it is not registered as an oracle).
class TruthProbe final : public qnav::StopCriterion {
 public:
  static qnav::ParamList parameters() { return {}; }
  TruthProbe(const qnav::Params&, const qnav::PluginContext& ctx) : has_truth_(ctx.ground_truth != nullptr) {}
  void reset(const qnav::ImageRGB&) override {}
  qnav::StopDecision decide(const qnav::StopInput&) override {
    qnav::StopDecision d;
    d.stop = has_truth_;
    return d;
  }

 private:
  bool has_truth_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::StopCriterion, TruthProbe, "truth_probe", "test double: reports whether it got ground truth")
QNAV_REGISTER_PLUGIN(qnav::FeatureMatcher, ConstantMatcher, "constant", "test double: fixed inlier count")
QNAV_REGISTER_PLUGIN(qnav::StopCriterion, CountingStop, "counting", "test double: stop after N decisions")

// stop_criterion "feature_match": stop once the current view matches the goal image I_g well
// enough. It matches with any feature_matcher plugin (nested under `matcher:`) and compares
// the RANSAC inlier count (or the putative match count) with a threshold.
#include "qnav/plugin/register.hpp"
#include "qnav/stages/feature_matcher.hpp"
#include "qnav/stages/stop_criterion.hpp"

namespace {

class FeatureMatchStop final : public qnav::StopCriterion {
 public:
  static qnav::ParamList parameters() {
    return {
        qnav::plugin_param<qnav::FeatureMatcher>("matcher", "orb", "feature matcher comparing I_g with the view"),
        qnav::param<int>("min_count", 25, "stop when the counted correspondences reach this").range(1, 100000),
        qnav::param<std::string>("count", "inliers", "which count to threshold").one_of({"inliers", "matches"}),
    };
  }

  FeatureMatchStop(const qnav::Params& p, const qnav::PluginContext& ctx)
      : matcher_(ctx.create<qnav::FeatureMatcher>(p.get<qnav::StageConfig>("matcher"))),
        min_count_(p.get_int("min_count")),
        use_inliers_(p.get<std::string>("count") == "inliers") {}

  void reset(const qnav::ImageRGB& goal_image) override { goal_ = goal_image; }

  qnav::StopDecision decide(const qnav::Observation& observation) override {
    qnav::StopDecision d;
    if (goal_.empty()) {
      d.reason = "no goal image (reset was not called)";
      return d;
    }
    const qnav::MatchResult m = matcher_->match(goal_, observation.rgb);
    const int count = use_inliers_ ? m.inliers : m.matches;
    d.confidence = static_cast<double>(count) / min_count_;
    d.stop = count >= min_count_;
    d.reason = std::to_string(count) + (use_inliers_ ? " inliers" : " matches") + " (threshold " +
               std::to_string(min_count_) + ")";
    return d;
  }

 private:
  std::unique_ptr<qnav::FeatureMatcher> matcher_;
  int min_count_;
  bool use_inliers_;
  qnav::ImageRGB goal_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::StopCriterion, FeatureMatchStop, "feature_match",
                     "stop when a feature matcher finds enough correspondences with the goal image")

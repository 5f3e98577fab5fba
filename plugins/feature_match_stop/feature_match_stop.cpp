// stop_criterion "feature_match": stop once the current view matches the goal image I_g well
// enough. It matches with any feature_matcher plugin (nested under `matcher:`) and compares
// the RANSAC inlier count (or the putative match count) with a threshold.
#include <algorithm>
#include <cmath>
#include <vector>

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
        qnav::param<double>("max_depth", 0.0,
                            "also require the median depth at the matched points below this, m (0: no depth check)")
            .range(0.0, 100.0),
    };
  }

  FeatureMatchStop(const qnav::Params& p, const qnav::PluginContext& ctx)
      : matcher_(ctx.create<qnav::FeatureMatcher>(p.get<qnav::StageConfig>("matcher"))),
        min_count_(p.get_int("min_count")),
        use_inliers_(p.get<std::string>("count") == "inliers"),
        max_depth_(p.get_double("max_depth")) {}

  void reset(const qnav::ImageRGB& goal_image) override { goal_ = goal_image; }

  qnav::StopDecision decide(const qnav::StopInput& input) override {
    const qnav::Observation& observation = *input.observation;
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
    if (d.stop && max_depth_ > 0) {
      // The goal is recognised; stop only once it is near (median depth at the matches).
      std::vector<float> depths;
      const qnav::DepthImage& depth = observation.depth;
      for (const auto& pt : m.points_b) {
        const int u = static_cast<int>(pt.x() + 0.5f), v = static_cast<int>(pt.y() + 0.5f);
        if (u < 0 || v < 0 || u >= depth.width || v >= depth.height) continue;
        const float z = *depth.at(u, v);
        if (std::isfinite(z) && z > 0) depths.push_back(z);
      }
      if (depths.empty()) {
        d.stop = false;
        d.reason += ", no depth at the matches";
      } else {
        std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
        const float median = depths[depths.size() / 2];
        d.stop = median <= max_depth_;
        d.reason += ", median depth " + std::to_string(median) + " m";
      }
    }
    return d;
  }

 private:
  std::unique_ptr<qnav::FeatureMatcher> matcher_;
  int min_count_;
  bool use_inliers_;
  double max_depth_;
  qnav::ImageRGB goal_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::StopCriterion, FeatureMatchStop, "feature_match",
                     "stop when a feature matcher finds enough correspondences with the goal image")

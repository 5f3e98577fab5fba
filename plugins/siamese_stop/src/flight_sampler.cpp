#include "qnav/siamese_stop/flight_sampler.hpp"

#include <memory>
#include <utility>

#include "qnav/error.hpp"
#include "qnav/evaluation/success.hpp"
#include "qnav/siamese_stop/stop_features.hpp"

namespace qnav::siamese {

namespace {

// The stop slot during a recorded flight: labels each decision's frame and lets it fly on.
class FlightRecorder : public StopCriterion {
 public:
  FlightRecorder(const GroundTruth& truth, const Episode& episode, FeatureMatcher* matcher, bool use_matcher,
                 const SamplerOptions& options, PairSet& set, FlightSamples& out)
      : truth_(truth), episode_(episode), matcher_(matcher), use_matcher_(use_matcher), options_(options), set_(set),
        out_(out) {}

  void reset(const ImageRGB& goal_image) override {
    goal_image_ = goal_image;
    goal_index_ = -1;
  }

  StopDecision decide(const StopInput& in) override {
    ++out_.decisions;
    if (!in.memory || !in.perception) return {};
    const GoalDescription& goal = in.memory->goal();
    if (!goal.has_object) {
      out_.goal_object = false;
      return {};
    }
    if (goal_index_ < 0) goal_index_ = set_.add_goal(goal.visual, goal.object_visual);
    const Observation& obs = *in.observation;
    const int matches = use_matcher_ ? matcher_->match(goal_image_, obs.rgb).inliers : -1;
    const FrameFeatures f = frame_features(*in.memory, *in.perception, obs, use_matcher_, matches, options_.max_depth);
    const SuccessJudgement j = judge_success(truth_, episode_.goal_object_id, obs.pose, true, options_.success_distance);
    std::vector<bool> labels(f.candidates.size(), false);
    if (j.success && !f.candidates.empty()) {
      const InstanceImage ids = truth_.instance_image(obs.pose);
      for (size_t i = 0; i < labels.size(); ++i)
        labels[i] = detection_share_on(in.perception->detections[i], ids, episode_.goal_object_id) >= 0.5;
    }
    set_.add_view(goal_index_, episode_.scene_id, "flight", j.success, f, labels);
    ++out_.views;
    out_.positives += j.success;
    return {};
  }

 private:
  const GroundTruth& truth_;
  const Episode& episode_;
  FeatureMatcher* matcher_;
  bool use_matcher_;
  const SamplerOptions& options_;
  PairSet& set_;
  FlightSamples& out_;
  ImageRGB goal_image_;
  int goal_index_ = -1;
};

}  // namespace

FlightSamples sample_flight(Pipeline& pipeline, const GroundTruth& truth, const Episode& episode,
                            const ImageRGB& goal_image, const NavigatorOptions& navigation, bool use_matcher,
                            const SamplerOptions& options, PairSet& set) {
  if (use_matcher && !pipeline.feature_matcher)
    throw Error("flight sampler: the matcher count is wanted but no feature matcher is configured");
  FlightSamples out;
  // The recorder holds the slot for this flight only; whatever was there comes back, also
  // when the flight throws.
  struct Slot {
    Pipeline& p;
    std::unique_ptr<StopCriterion> saved;
    ~Slot() { p.stop_criterion = std::move(saved); }
  } slot{pipeline, std::move(pipeline.stop_criterion)};
  pipeline.stop_criterion = std::make_unique<FlightRecorder>(truth, episode, pipeline.feature_matcher.get(),
                                                             use_matcher, options, set, out);
  NavigatorOptions nav = navigation;
  nav.require_stop_criterion = true;
  out.termination = navigate(pipeline, episode, goal_image, nav).termination;
  return out;
}

}  // namespace qnav::siamese

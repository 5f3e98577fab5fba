// stop_criterion "siamese": the paper's learned stop ("a lightweight Siamese classifier
// following Modular ImageNav; it issues a stop signal once the target is confidently
// detected"). Each detection of the current frame is a candidate; the network (SiameseNet, on
// the frozen embeddings of the memory graph and a few scalars) gives p(the goal instance is in
// view within the success distance) per candidate, and the agent stops when the highest p
// reaches `threshold` (with `consecutive` > 1: at that many decisions in a row, on the same
// object node: one false positive in a hundred decisions ends an episode, and a second view
// 1.5 s later rarely repeats it). A thin adapter over libqnav_siamese, which `qnav train-stop`
// trains.
#include <algorithm>
#include <filesystem>
#include <sstream>

#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/memory/memory_graph.hpp"
#include "qnav/memory/perception.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/siamese_stop/checkpoint_path.hpp"
#include "qnav/siamese_stop/siamese_net.hpp"
#include "qnav/stages/feature_matcher.hpp"
#include "qnav/stages/stop_criterion.hpp"

namespace {

using qnav::siamese::SiameseNet;

struct SiameseStopOptions {
  std::string checkpoint;   // "" = the committed checkpoint for ours_greedy's encoders
  double threshold = 0.5;   // stop when the highest candidate probability reaches this
  int consecutive = 1;      // ... at this many decisions in a row on the same object node
};

class SiameseStop final : public qnav::StopCriterion {
 public:
  static qnav::ParamList parameters() {
    const SiameseStopOptions d;
    return {
        qnav::param<std::string>("checkpoint", d.checkpoint,
                                 "checkpoint from 'qnav train-stop' (empty: the committed one for the colour-histogram "
                                 "+ WordNet encoders of ours_greedy)"),
        qnav::param<double>("threshold", d.threshold, "stop when the highest candidate probability reaches this")
            .range(0.0, 1.0),
        qnav::param<int>("consecutive", d.consecutive,
                         "stop only when the same object node reaches the threshold at this many decisions in a row")
            .range(1, 100),
        qnav::plugin_param<qnav::FeatureMatcher>(
            "matcher", "orb", "counts correspondences between I_g and the view; used only by checkpoints trained with it"),
    };
  }

  SiameseStop(const qnav::Params& p, const qnav::PluginContext& ctx)
      : key_(ctx.key_path),
        threshold_(p.get_double("threshold")),
        max_depth_(ctx.settings->camera.max_depth),
        consecutive_(p.get_int("consecutive")) {
    try {
      checkpoint_ = qnav::siamese::resolve_checkpoint(p.get<std::string>("checkpoint"));
      net_ = std::make_unique<SiameseNet>(SiameseNet::load(checkpoint_));
    } catch (const qnav::Error& e) {
      throw qnav::ConfigError(key_ + ".checkpoint: " + e.what());
    }
    if (net_->shape().inputs.matcher) matcher_ = ctx.create<qnav::FeatureMatcher>(p.get<qnav::StageConfig>("matcher"));
  }

  void reset(const qnav::ImageRGB& goal_image) override {
    goal_ = goal_image;
    streak_node_ = -1;
    streak_ = 0;
    streak_time_ = -1e300;
  }

  qnav::StopDecision decide(const qnav::StopInput& in) override {
    if (!in.memory || !in.perception)
      throw qnav::Error(key_ + ": the siamese stop classifies the memory graph's detections; configure "
                               "pipeline.detector (and pipeline.observation_encoder, object_encoder, label_encoder) so "
                               "the loop builds one");
    qnav::StopDecision d;
    if (!in.memory->goal().has_object) {
      d.reason = "no goal object was detected in the goal image";
      return d;
    }
    const bool use_matcher = matcher_ != nullptr;
    const int matches = use_matcher && !goal_.empty() ? matcher_->match(goal_, in.observation->rgb).inliers : -1;
    const qnav::siamese::FrameFeatures f =
        qnav::siamese::frame_features(*in.memory, *in.perception, *in.observation, use_matcher, matches, max_depth_);
    if (f.candidates.empty()) {
      streak_ = 0;
      streak_time_ = in.observation->time;
      streak_position_ = in.observation->pose.position;
      d.reason = "no detection";
      return d;
    }
    net_->check_inputs(f.sizes, checkpoint_.string());
    const std::vector<float> p = net_->probabilities(f);
    const size_t best = static_cast<size_t>(std::max_element(p.begin(), p.end()) - p.begin());
    const auto& s = f.candidates[best].scalars;
    std::ostringstream os;
    os.precision(3);
    os << f.candidates[best].description << " p " << p[best] << " (threshold " << threshold_ << "; visual "
       << s[qnav::siamese::kObjectSimilarity] << ", semantic " << s[qnav::siamese::kSemanticSimilarity] << ", at "
       << s[qnav::siamese::kBoxDistance] << " m)";
    d.confidence = p[best];
    // The streak counts views in a row whose best candidate passes, on one object node. A
    // decision on the frame already counted (after a planning failure the loop decides again
    // on the same o_t) neither adds to it nor breaks it: a second view must be another frame.
    const int node = f.candidates[best].object_node;
    const bool new_view = in.observation->time != streak_time_ || in.observation->pose.position != streak_position_;
    if (new_view) {
      if (p[best] >= threshold_) {
        streak_ = node == streak_node_ ? streak_ + 1 : 1;
        streak_node_ = node;
      } else {
        streak_ = 0;
      }
      streak_time_ = in.observation->time;
      streak_position_ = in.observation->pose.position;
    }
    if (consecutive_ > 1) os << ", " << streak_ << " of " << consecutive_ << " in a row";
    d.stop = consecutive_ <= 1 ? p[best] >= threshold_ : streak_ >= consecutive_;
    d.reason = (d.stop ? "goal object " : "best ") + os.str();
    return d;
  }

 private:
  std::string key_;
  double threshold_, max_depth_;
  int consecutive_;
  int streak_node_ = -1, streak_ = 0;
  double streak_time_ = -1e300;  // the view last counted
  Eigen::Vector3d streak_position_ = Eigen::Vector3d::Constant(1e300);
  std::filesystem::path checkpoint_;
  std::unique_ptr<SiameseNet> net_;
  std::unique_ptr<qnav::FeatureMatcher> matcher_;
  qnav::ImageRGB goal_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::StopCriterion, SiameseStop, "siamese",
                     "learned Siamese stop: stops when a detection is, by the trained classifier, the goal in reach")

// node_generator "oracle_recognition" (oracle): perfect recognition of the goal instance. Once
// the goal has been in view at a decision (at least `min_pixels` of it in the camera image),
// every later decision gets one shortcut node: the nearest success pose of the goal (the end of
// the true shortest path), looking at it. Before that it offers nothing, so the exploration
// nodes decide where to fly. With an exploration policy and `oracle_success` this is the
// paper's FUEL baseline with a goal-image detection module that never errs: the ceiling that
// exploration leaves for recognition (docs/exploration.md). Only decision frames are read; a
// goal glimpsed in the middle of a flight is recognised at the next decision that sees it.
#include <algorithm>

#include "qnav/error.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/node_generator.hpp"
#include "success_node.hpp"

namespace {

class OracleRecognition final : public qnav::NodeGenerator {
 public:
  static qnav::ParamList parameters() {
    return {qnav::param<int>("min_pixels", 0,
                             "pixels of the goal instance in the decision's view that count as recognising it; "
                             "0 = the environment's 'in view' threshold (the success test's)")
                .range(0, 1 << 24)};
  }
  OracleRecognition(const qnav::Params& p, const qnav::PluginContext& ctx)
      : truth_(ctx.ground_truth), min_pixels_(p.get_int("min_pixels")) {
    if (!truth_) throw qnav::Error("oracle_recognition needs an environment with ground truth");
  }
  void reset() override { recognised_ = false; }
  std::vector<qnav::ActionNode> generate(const qnav::NodeGenerationInput& in) override {
    const qnav::Pose& pose = in.observation->pose;
    if (!recognised_) {
      const int need = min_pixels_ > 0 ? min_pixels_ : std::max(1, truth_->min_visible_pixels());
      recognised_ = truth_->visible_pixels(truth_->goal_instance(), pose) >= need;
    }
    if (!recognised_) return {};
    const auto node = qnav::oracle::success_node(*truth_, pose.position);
    if (!node) return {};
    return {*node};
  }

 private:
  const qnav::GroundTruth* truth_;
  int min_pixels_;
  bool recognised_ = false;
};

}  // namespace

QNAV_REGISTER_ORACLE_PLUGIN(qnav::NodeGenerator, OracleRecognition, "oracle_recognition",
                            "oracle: perfect recognition; once the goal is in view at a decision, its nearest success pose")

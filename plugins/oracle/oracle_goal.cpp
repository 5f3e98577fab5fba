// node_generator "oracle_goal" (oracle): one action node, the nearest success pose of the goal
// instance (end of the true shortest path), looking at the instance.
#include "qnav/error.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/node_generator.hpp"
#include "success_node.hpp"

namespace {

class OracleGoal final : public qnav::NodeGenerator {
 public:
  static qnav::ParamList parameters() { return {}; }
  OracleGoal(const qnav::Params&, const qnav::PluginContext& ctx) : truth_(ctx.ground_truth) {
    if (!truth_) throw qnav::Error("oracle_goal needs an environment with ground truth");
  }
  std::vector<qnav::ActionNode> generate(const qnav::NodeGenerationInput& in) override {
    const auto node = qnav::oracle::success_node(*truth_, in.observation->pose.position);
    if (!node) return {};
    return {*node};
  }

 private:
  const qnav::GroundTruth* truth_;
};

}  // namespace

QNAV_REGISTER_ORACLE_PLUGIN(qnav::NodeGenerator, OracleGoal, "oracle_goal",
                            "oracle: the nearest success pose of the goal instance")

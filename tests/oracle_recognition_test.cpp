// oracle_recognition: perfect recognition of the goal instance for exploration runs. It offers
// nothing until the goal is in view at a decision, then the goal's nearest success pose at every
// decision of the episode; reset() forgets; it refuses to run without `oracle: true`.
#include <gtest/gtest.h>

#include "qnav/config/config.hpp"
#include "qnav/error.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/pipeline.hpp"
#include "stub_ground_truth.hpp"

using namespace qnav;

namespace {

PluginRegistry& registry() {
  static PluginRegistry reg({QNAV_BUILD_PLUGIN_DIR});
  return reg;
}

// The goal shows `pixels` pixels from every pose; its success pose is at (3, 0, 1) unless
// `reachable` is false.
class SettableTruth final : public test::StubGroundTruth {
 public:
  SettableTruth() { goal = 4; }
  int visible_pixels(int id, const Pose&) const override { return id == goal ? pixels : 0; }
  std::vector<Eigen::Vector3d> optimal_path(const Eigen::Vector3d& from) const override {
    if (!reachable) return {};
    return {from, Eigen::Vector3d(3, 0, 1)};
  }
  double success_yaw(const Eigen::Vector3d&) const override { return 1.25; }
  bool reachable = true;
};

struct Made {
  Made(const std::string& yaml, const GroundTruth& truth) : config(Config::parse(yaml, "inline.yaml")) {
    generator = registry().create<NodeGenerator>(config.stage("pipeline.node_generators.recognition"), settings, &truth);
  }
  std::vector<ActionNode> at_decision() {
    NodeGenerationInput in;
    in.observation = &observation;
    return generator->generate(in);
  }
  Config config;
  Settings settings;
  Observation observation;
  std::unique_ptr<NodeGenerator> generator;
};

TEST(OracleRecognition, NothingUntilTheGoalIsInViewThenItsSuccessPoseAtEveryDecision) {
  SettableTruth truth;
  Made m("pipeline:\n  node_generators:\n    recognition: {type: oracle_recognition, oracle: true}\n", truth);
  m.observation.pose = Pose::from_position_yaw({0, 0, 1}, 0);
  truth.pixels = 149;  // below the environment's 'in view' threshold
  EXPECT_TRUE(m.at_decision().empty());
  truth.pixels = 150;
  std::vector<ActionNode> nodes = m.at_decision();
  ASSERT_EQ(nodes.size(), 1u);
  EXPECT_EQ(nodes[0].kind, ActionNode::Kind::shortcut);
  EXPECT_NEAR((nodes[0].viewpoint.position - Eigen::Vector3d(3, 0, 1)).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(nodes[0].viewpoint.yaw, 1.25);
  truth.pixels = 0;  // out of view again: recognised once is recognised for the episode
  EXPECT_EQ(m.at_decision().size(), 1u);
  truth.reachable = false;  // no path to a success pose: no node, but still recognised
  EXPECT_TRUE(m.at_decision().empty());
  truth.reachable = true;
  EXPECT_EQ(m.at_decision().size(), 1u);
  m.generator->reset();  // a new episode
  EXPECT_TRUE(m.at_decision().empty());
}

TEST(OracleRecognition, MinPixelsSetsTheThresholdAndTheOracleFlagIsRequired) {
  SettableTruth truth;
  Made m("pipeline:\n  node_generators:\n    recognition: {type: oracle_recognition, oracle: true, min_pixels: 40}\n",
         truth);
  truth.pixels = 39;
  EXPECT_TRUE(m.at_decision().empty());
  truth.pixels = 40;
  EXPECT_EQ(m.at_decision().size(), 1u);
  EXPECT_THROW(Made("pipeline:\n  node_generators:\n    recognition: {type: oracle_recognition}\n", truth), Error);
  EXPECT_THROW(Made("pipeline:\n  node_generators:\n    recognition: {type: oracle_recognition, oracle: true, "
                    "min_pixels: -1}\n",
                    truth),
               Error);
}

}  // namespace

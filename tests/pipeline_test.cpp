// The pipeline section: slots, named node generators, unknown stages, building real plugins.
#include <gtest/gtest.h>

#include "qnav/pipeline.hpp"

using namespace qnav;

namespace {

const std::string kBase = std::string(QNAV_SOURCE_DIR) + "/configs/base.yaml";

PluginRegistry& product_registry() {
  static PluginRegistry reg({QNAV_BUILD_PLUGIN_DIR});
  return reg;
}

TEST(Pipeline, BaseConfigBuildsWithRealPlugins) {
  const auto owned = Pipeline::build(Config::load(kBase), product_registry());
  const Pipeline& p = *owned;
  ASSERT_TRUE(p.stop_criterion);
  EXPECT_FALSE(p.feature_matcher);  // its settings are a template the stop interpolates
  EXPECT_FALSE(p.environment);
  ASSERT_EQ(p.entries.size(), 1u);
  EXPECT_EQ(p.entries[0].key_path, "pipeline.stop_criterion");
  EXPECT_EQ(p.entries[0].params.get<StageConfig>("matcher").type(), "orb");
  const std::string text = describe_pipeline(p.entries);
  EXPECT_NE(text.find("pipeline.stop_criterion: feature_match  [stop_criterion, qnav_feature_match_stop.so]"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("min_count: 25"), std::string::npos) << text;
}

TEST(Pipeline, NullRemovesAStage) {
  const auto owned = Pipeline::build(
      Config::load(kBase, {"pipeline.stop_criterion=null", "pipeline.observation_encoder.type=color_histogram"}),
      product_registry());
  const Pipeline& p = *owned;
  EXPECT_TRUE(p.observation_encoder);
  EXPECT_FALSE(p.stop_criterion);
  EXPECT_EQ(p.entries.size(), 1u);
}

// A stage the loop would build and never call is refused, naming the slot and what it needs.
TEST(Pipeline, ConfiguredStagesMustBeUsed) {
  for (const std::string slot : {"feature_matcher", "object_encoder", "label_encoder"}) {
    const std::string type = slot == "feature_matcher" ? "orb" : slot == "object_encoder" ? "color_histogram" : "label_id";
    try {
      Pipeline::check(Config::load(kBase, {"pipeline." + slot + ".type=" + type}), product_registry());
      FAIL() << slot << ": no error";
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("pipeline." + slot + ": configured but never used"), std::string::npos) << msg;
      EXPECT_NE(msg.find("needs pipeline.detector"), std::string::npos) << msg;
    }
  }
  // With a detector the same stages are used (the memory graph's object layer and shortcuts).
  EXPECT_NO_THROW(Pipeline::check(Config::load(kBase, {"pipeline.feature_matcher.type=orb",
                                                       "pipeline.object_encoder.type=color_histogram",
                                                       "pipeline.detector.type=centernet"}),
                                  product_registry()));
}

TEST(Pipeline, UnknownStageIsAnError) {
  try {
    Pipeline::check(Config::load(kBase, {"pipeline.stop_critrion.type=orb"}), product_registry());
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("pipeline.stop_critrion: unknown stage (did you mean 'stop_criterion'?)"),
              std::string::npos)
        << e.what();
  }
}

TEST(Pipeline, NodeGeneratorsAreNamedInstances) {
  try {
    Pipeline::check(Config::load(kBase, {"pipeline.node_generators.frontier.type=frontier_viewpoint"}),
                    product_registry());
    FAIL() << "no error";
  } catch (const PluginError& e) {
    // The instance's own key path, and the stage interface it must implement.
    EXPECT_NE(std::string(e.what()).find("pipeline.node_generators.frontier.type: unknown node_generator type"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("frontier_viewpoints"), std::string::npos) << e.what();  // did you mean
  }
  EXPECT_THROW(Pipeline::check(Config::load(kBase, {"pipeline.node_generators=3"}), product_registry()), ConfigError);
}

TEST(Pipeline, SlotsFollowThePapersDataFlow) {
  std::vector<std::string> keys;
  for (const auto& s : pipeline_slots()) keys.push_back(s.key);
  const std::vector<std::string> expected = {"environment",     "occupancy_map",    "detector",
                                             "observation_encoder", "object_encoder", "label_encoder",
                                             "feature_matcher", "node_generators",  "selection_policy",
                                             "trajectory_planner", "stop_criterion"};
  EXPECT_EQ(keys, expected);
}

}  // namespace

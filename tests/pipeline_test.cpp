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
  ASSERT_TRUE(p.feature_matcher);
  ASSERT_TRUE(p.stop_criterion);
  EXPECT_FALSE(p.environment);
  ASSERT_EQ(p.entries.size(), 2u);
  EXPECT_EQ(p.entries[0].key_path, "pipeline.feature_matcher");
  EXPECT_EQ(p.entries[0].info->type, "orb");
  const std::string text = describe_pipeline(p.entries);
  EXPECT_NE(text.find("pipeline.stop_criterion: feature_match  [stop_criterion, qnav_feature_match_stop.so]"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("min_count: 25"), std::string::npos) << text;
}

TEST(Pipeline, NullRemovesAStage) {
  const auto owned = Pipeline::build(Config::load(kBase, {"pipeline.stop_criterion=null"}), product_registry());
  const Pipeline& p = *owned;
  EXPECT_TRUE(p.feature_matcher);
  EXPECT_FALSE(p.stop_criterion);
  EXPECT_EQ(p.entries.size(), 1u);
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

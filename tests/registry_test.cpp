// The plugin registry: creation by type, unknown types, missing / broken / stale libraries,
// parameter errors, oracle declarations, nested plugins, shadowing and lifetime.
#include <gtest/gtest.h>

#include <filesystem>

#include "qnav/abi.hpp"
#include "qnav/config/config.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/feature_matcher.hpp"
#include "qnav/stages/stop_criterion.hpp"
#include "test_util.hpp"
#include "stub_ground_truth.hpp"

using namespace qnav;
namespace fs = std::filesystem;

namespace {

const fs::path kRoot = QNAV_TEST_PLUGIN_ROOT;
const fs::path kGood = kRoot / "good";

// The stage map at `pipeline.stop` of an inline config.
struct Inline {
  explicit Inline(const std::string& yaml) : config(Config::parse(yaml, "inline.yaml")) {}
  StageConfig stage(const std::string& path = "pipeline.stop") const { return config.stage(path); }
  Config config;
  Settings settings;
};

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Registry, CreatesByTypeWithValidatedParameters) {
  PluginRegistry reg({kGood});
  Inline c("pipeline:\n  stop: {type: counting, threshold: 3, gain: 2.0}\n");
  auto stop = reg.create<StopCriterion>(c.stage(), c.settings);
  ASSERT_TRUE(stop);
  stop->reset(ImageRGB(4, 4));
  Observation o;
  EXPECT_FALSE(stop->decide(o).stop);
  EXPECT_FALSE(stop->decide(o).stop);
  const StopDecision third = stop->decide(o);
  EXPECT_TRUE(third.stop);
  EXPECT_DOUBLE_EQ(third.confidence, 6.0);  // gain 2 x count 3
  const PluginInfo* info = reg.find("stop_criterion", "counting");
  ASSERT_NE(info, nullptr);
  EXPECT_EQ(fs::path(info->library).filename(), "qnav_test_stop.so");
}

TEST(Registry, NestedPluginsReceiveTheirOwnParameters) {
  PluginRegistry reg({kGood});
  Inline c("pipeline:\n  stop: {type: counting, threshold: 5, mode: match, matcher: {type: constant, inliers: 9}}\n");
  auto stop = reg.create<StopCriterion>(c.stage(), c.settings);
  stop->reset(ImageRGB(4, 4));
  EXPECT_TRUE(stop->decide(Observation{}).stop);  // 9 inliers >= 5
  Inline low("pipeline:\n  stop: {type: counting, threshold: 5, mode: match, matcher: {type: constant, inliers: 2}}\n");
  auto stop_low = reg.create<StopCriterion>(low.stage(), low.settings);
  stop_low->reset(ImageRGB(4, 4));
  EXPECT_FALSE(stop_low->decide(Observation{}).stop);
}

TEST(Registry, NestedParameterErrorsCarryTheFullKeyPath) {
  PluginRegistry reg({kGood});
  Inline c("pipeline:\n  stop:\n    type: counting\n    threshold: 5\n    matcher:\n      type: constant\n      inliers: -4\n");
  const std::string msg = error_of([&] { reg.validate("stop_criterion", c.stage()); });
  EXPECT_NE(msg.find("inline.yaml:7: pipeline.stop.matcher.inliers: value \"-4\" is out of range [0, 1000]"),
            std::string::npos)
      << msg;
}

TEST(Registry, UnknownTypeListsTypesFoldersAndSuggestion) {
  PluginRegistry reg({kGood, kRoot / "no_such_folder"});
  Inline c("pipeline:\n  stop: {type: countng, threshold: 3}\n");
  const std::string msg = error_of([&] { reg.create<StopCriterion>(c.stage(), c.settings); });
  EXPECT_NE(msg.find("inline.yaml:2: pipeline.stop.type: unknown stop_criterion type 'countng'"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("did you mean 'counting'?"), std::string::npos) << msg;
  EXPECT_NE(msg.find("available stop_criterion types:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("counting  (qnav_test_stop.so)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("oracle_stop  (qnav_test_oracle.so)"), std::string::npos) << msg;
  EXPECT_NE(msg.find(kGood.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find((kRoot / "no_such_folder").string() + "  (does not exist)"), std::string::npos) << msg;
}

TEST(Registry, TypeOfAnotherStageIsPointedOut) {
  PluginRegistry reg({kGood});
  Inline c("pipeline:\n  stop: {type: constant}\n");
  const std::string msg = error_of([&] { reg.validate("stop_criterion", c.stage()); });
  EXPECT_NE(msg.find("'constant' is a feature_matcher plugin, not a stop_criterion plugin"), std::string::npos) << msg;
}

TEST(Registry, TypeMustBeAName) {
  PluginRegistry reg({kGood});
  Inline c("pipeline:\n  stop: {type: [counting]}\n");
  const std::string msg = error_of([&] { reg.validate("stop_criterion", c.stage()); });
  EXPECT_NE(msg.find("pipeline.stop.type: must be a plugin type name, got [counting]"), std::string::npos) << msg;
}

TEST(Registry, OnlyQnavLibrariesAreLoaded) {
  test::TempDir d;
  d.write("libsomething_else.so", "not ours, not even an ELF file");
  PluginRegistry reg({d.path()});
  EXPECT_TRUE(reg.failures().empty());
  EXPECT_TRUE(reg.libraries().empty());
}

TEST(Registry, MissingTypeKey) {
  PluginRegistry reg({kGood});
  Inline c("pipeline:\n  stop: {threshold: 3}\n");
  const std::string msg = error_of([&] { reg.validate("stop_criterion", c.stage()); });
  EXPECT_NE(msg.find("pipeline.stop: missing 'type:' (available stop_criterion types: counting, oracle_stop, truth_probe)"),
            std::string::npos)
      << msg;
}

TEST(Registry, BadParametersNameFileKeyAndValue) {
  PluginRegistry reg({kGood});
  auto msg = [&](const std::string& yaml) {
    Inline c(yaml);
    return error_of([&] { reg.create<StopCriterion>(c.stage(), c.settings); });
  };
  EXPECT_NE(msg("pipeline:\n  stop: {type: counting, threshold: 3, gian: 1}\n")
                .find("inline.yaml:2: pipeline.stop.gian: unknown key (did you mean 'gain'?)"),
            std::string::npos);
  EXPECT_NE(msg("pipeline:\n  stop: {type: counting, threshold: three}\n")
                .find("pipeline.stop.threshold: value \"three\" is not an integer"),
            std::string::npos);
  EXPECT_NE(msg("pipeline:\n  stop: {type: counting, threshold: 500}\n")
                .find("pipeline.stop.threshold: value \"500\" is out of range [1, 100]"),
            std::string::npos);
  EXPECT_NE(msg("pipeline:\n  stop: {type: counting}\n").find("pipeline.stop.threshold: required key is missing"),
            std::string::npos);
  EXPECT_NE(msg("pipeline:\n  stop: {type: counting, threshold: 2, oracle: maybe}\n")
                .find("pipeline.stop.oracle: value 'maybe' is not a boolean"),
            std::string::npos);
}

TEST(Registry, ConstructorFailuresAreWrappedWithContext) {
  PluginRegistry reg({kGood});
  Inline c("pipeline:\n  stop: {type: counting, threshold: 2, weights: [0, 0, 0, 0, 0]}\n");
  const std::string msg = error_of([&] { reg.create<StopCriterion>(c.stage(), c.settings); });
  EXPECT_NE(msg.find("pipeline.stop: creating stop_criterion 'counting'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("qnav_test_stop.so"), std::string::npos) << msg;
  EXPECT_NE(msg.find("at most 4 weights"), std::string::npos) << msg;
}

TEST(Registry, OraclesMustBeDeclared) {
  PluginRegistry reg({kGood});
  Inline undeclared("pipeline:\n  stop: {type: oracle_stop}\n");
  const std::string msg = error_of([&] { reg.create<StopCriterion>(undeclared.stage(), undeclared.settings); });
  EXPECT_NE(msg.find("reads simulator ground truth; declare it with 'oracle: true'"), std::string::npos) << msg;
  Inline declared("pipeline:\n  stop: {type: oracle_stop, oracle: true}\n");
  auto stop = reg.create<StopCriterion>(declared.stage(), declared.settings);
  EXPECT_TRUE(stop->decide(Observation{}).stop);  // the plugin saw context.oracle == true
  EXPECT_TRUE(reg.find("stop_criterion", "oracle_stop")->oracle);
}

TEST(Registry, GroundTruthReachesOnlyRegisteredOracles) {
  PluginRegistry reg({kGood});
  // A type not registered as an oracle gets no ground truth even if its config claims it.
  const test::StubGroundTruth truth;
  Inline claimed("pipeline:\n  stop: {type: truth_probe, oracle: true}\n");
  auto not_oracle = reg.create<StopCriterion>(claimed.stage(), claimed.settings, &truth);
  EXPECT_FALSE(not_oracle->decide(Observation{}).stop);
  Inline declared("pipeline:\n  stop: {type: oracle_stop, oracle: true}\n");
  auto oracle = reg.create<StopCriterion>(declared.stage(), declared.settings, &truth);
  EXPECT_TRUE(oracle->decide(Observation{}).stop);  // oracle_stop saw context.oracle == true
}

TEST(Registry, MissingLibraryIsReportedWithDlerror) {
  test::TempDir d;
  fs::create_symlink(d.path() / "gone" / "qnav_gone.so", d.path() / "qnav_missing.so");
  PluginRegistry reg({d.path()});
  ASSERT_EQ(reg.failures().size(), 1u);
  EXPECT_NE(reg.failures()[0].reason.find("No such file or directory"), std::string::npos) << reg.failures()[0].reason;
  const std::string msg = reg.unknown_type_message("stop_criterion", "anything");
  EXPECT_NE(msg.find("libraries that failed to load"), std::string::npos) << msg;
  EXPECT_NE(msg.find("qnav_missing.so"), std::string::npos) << msg;
}

TEST(Registry, CorruptLibraryIsReportedWithDlerror) {
  test::TempDir d;
  std::string junk;
  for (int i = 0; i < 40; ++i) junk += "this is not an ELF file, it is a config someone renamed\n";
  d.write("qnav_corrupt.so", junk);
  PluginRegistry reg({d.path(), kGood});
  ASSERT_EQ(reg.failures().size(), 1u);
  EXPECT_NE(reg.failures()[0].library.find("qnav_corrupt.so"), std::string::npos);
  EXPECT_NE(reg.failures()[0].reason.find("qnav_corrupt.so"), std::string::npos) << reg.failures()[0].reason;
  EXPECT_NE(reg.failures()[0].reason.find("invalid ELF header"), std::string::npos) << reg.failures()[0].reason;
  // The good libraries still load.
  EXPECT_NE(reg.find("stop_criterion", "counting"), nullptr);
}

TEST(Registry, UnresolvedSymbolIsReportedWithDlerror) {
  PluginRegistry reg({kRoot / "undefined"});
  ASSERT_EQ(reg.failures().size(), 1u);
  EXPECT_NE(reg.failures()[0].reason.find("undefined symbol: qnav_test_symbol_that_does_not_exist"), std::string::npos)
      << reg.failures()[0].reason;
}

TEST(Registry, OtherAbiVersionIsRefused) {
  PluginRegistry reg({kRoot / "abi"});
  EXPECT_EQ(reg.find("stop_criterion", "stale_stop"), nullptr);
  ASSERT_EQ(reg.failures().size(), 1u);
  const std::string& why = reg.failures()[0].reason;
  EXPECT_NE(why.find("built against qnav plugin ABI version 999"), std::string::npos) << why;
  EXPECT_NE(why.find("has ABI version " + std::to_string(QNAV_ABI_VERSION)), std::string::npos) << why;
  EXPECT_NE(why.find("rebuild the plugin"), std::string::npos) << why;
  Inline c("pipeline:\n  stop: {type: stale_stop}\n");
  const std::string msg = error_of([&] { reg.validate("stop_criterion", c.stage()); });
  EXPECT_NE(msg.find("ABI version 999"), std::string::npos) << msg;
}

TEST(Registry, FirstRegistrationWinsAndLaterOnesAreShadowed) {
  PluginRegistry reg({kGood, kRoot / "shadow"});
  ASSERT_NE(reg.find("stop_criterion", "counting"), nullptr);
  EXPECT_EQ(fs::path(reg.find("stop_criterion", "counting")->library).filename(), "qnav_test_stop.so");
  bool seen = false;
  for (const auto& s : reg.shadowed())
    if (s.type == "counting" && fs::path(s.library).filename() == "qnav_test_stop_copy.so") seen = true;
  EXPECT_TRUE(seen);
  // The same folder listed twice loads each library once and shadows nothing.
  PluginRegistry twice({kGood, kGood});
  EXPECT_TRUE(twice.shadowed().empty());
  EXPECT_EQ(twice.libraries().size(), 2u);
}

TEST(Registry, ObjectsOutliveTheRegistryThatMadeThem) {
  std::unique_ptr<StopCriterion> stop;
  {
    PluginRegistry reg({kGood});
    Inline c("pipeline:\n  stop: {type: counting, threshold: 1}\n");
    stop = reg.create<StopCriterion>(c.stage(), c.settings);
  }
  stop->reset(ImageRGB(2, 2));
  EXPECT_TRUE(stop->decide(Observation{}).stop);  // its code is still mapped (RTLD_NODELETE)
}

TEST(Registry, ListsByStage) {
  PluginRegistry reg({kGood});
  const auto stops = reg.list("stop_criterion");
  ASSERT_EQ(stops.size(), 3u);
  EXPECT_EQ(stops[0]->type, "counting");
  EXPECT_EQ(stops[1]->type, "oracle_stop");
  EXPECT_EQ(stops[2]->type, "truth_probe");
  EXPECT_EQ(reg.list("feature_matcher").size(), 1u);
  EXPECT_TRUE(reg.list("environment").empty());
}

TEST(Registry, DefaultFoldersIncludeTheBuildPluginFolder) {
  const auto folders = default_plugin_folders();
  ASSERT_FALSE(folders.empty());
  EXPECT_EQ(fs::weakly_canonical(folders[0]), fs::weakly_canonical(QNAV_BUILD_PLUGIN_DIR));
}

}  // namespace

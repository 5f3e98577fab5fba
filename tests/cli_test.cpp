// The `qnav` command: help, plugins, config show, pipeline, and its error exits.
#include <gtest/gtest.h>

#include "test_util.hpp"

using qnav::test::run_command;

namespace {

const std::string kCli = QNAV_CLI;
const std::string kBase = std::string(QNAV_SOURCE_DIR) + "/configs/base.yaml";
// Run with only the product plugins (no test doubles, no user folders).
std::string qnav(const std::string& args) { return "env -u QNAV_PLUGIN_PATH " + kCli + " " + args; }

TEST(Cli, HelpListsCommandsAndEachCommandHasHelp) {
  const auto r = run_command(qnav("--help"));
  EXPECT_EQ(r.exit_code, 0);
  for (const char* c : {"plugins", "config", "pipeline", "docs"}) {
    EXPECT_NE(r.output.find(std::string("  ") + c), std::string::npos) << c;
    const auto h = run_command(qnav(std::string(c) + " --help"));
    EXPECT_EQ(h.exit_code, 0) << c;
    EXPECT_NE(h.output.find("usage: qnav " + std::string(c)), std::string::npos) << h.output;
  }
  EXPECT_EQ(run_command(qnav("")).exit_code, 2);
  const auto bad = run_command(qnav("fly"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("unknown command 'fly'"), std::string::npos);
}

TEST(Cli, PluginsListsStagesTypesAndLibraries) {
  const auto r = run_command(qnav("plugins"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const size_t matchers = r.output.find("feature_matcher:\n");
  ASSERT_NE(matchers, std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\n  orb ", matchers), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("qnav_orb_matcher.so"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("stop_criterion:\n  feature_match"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("folders searched:"), std::string::npos);
  EXPECT_EQ(r.output.find("counting"), std::string::npos) << "test doubles leaked into the product folder";
}

TEST(Cli, DescribePrintsParametersWithDefaultsAndDocs) {
  const auto r = run_command(qnav("plugins --describe orb"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("orb  (feature_matcher)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ratio"), std::string::npos);
  EXPECT_NE(r.output.find("0.8"), std::string::npos);
  EXPECT_NE(r.output.find("Lowe ratio test"), std::string::npos);
  const auto missing = run_command(qnav("plugins --describe orbb"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("did you mean 'orb'?"), std::string::npos) << missing.output;
}

TEST(Cli, PluginPathAddsFolders) {
  const auto r = run_command("QNAV_PLUGIN_PATH=" + std::string(QNAV_TEST_PLUGIN_ROOT) + "/good " + kCli +
                             " plugins --stage stop_criterion");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("counting"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("oracle_stop"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("[oracle]"), std::string::npos) << r.output;
}

TEST(Cli, ConfigShowPrintsTheMergedConfig) {
  const auto r = run_command(qnav("config show " + kBase + " camera.width=128 pipeline.stop_criterion.min_count=40"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("width: 128"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("min_count: 40"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("# override: camera.width=128"), std::string::npos);
  const auto o = run_command(qnav("config show " + kBase + " --origins"));
  EXPECT_NE(o.output.find("# camera.width <- " + kBase + ":7"), std::string::npos) << o.output;
}

TEST(Cli, ConfigShowFailsClearly) {
  auto r = run_command(qnav("config show " + kBase + " pipeline.stop_criterion.min_count=lots"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("qnav: error: override 'pipeline.stop_criterion.min_count=lots': "
                          "pipeline.stop_criterion.min_count: value \"lots\" is not an integer"),
            std::string::npos)
      << r.output;
  r = run_command(qnav("config show /nonexistent/x.yaml"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("/nonexistent/x.yaml: config file not found"), std::string::npos) << r.output;
  r = run_command(qnav("config show"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("missing CONFIG"), std::string::npos) << r.output;
  r = run_command(qnav("config show " + kBase + " templates.matcher.type=surf"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("unknown feature_matcher type 'surf'"), std::string::npos) << r.output;
}

TEST(Cli, PipelinePrintsTheLoadedPipeline) {
  const auto r = run_command(qnav("pipeline " + kBase));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("pipeline.stop_criterion: feature_match  [stop_criterion, qnav_feature_match_stop.so]"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("1 stage(s) created"), std::string::npos) << r.output;
}

TEST(Cli, CrossKeyErrorsNameTheKeyPath) {
  const std::string cfg = std::string(QNAV_SOURCE_DIR) + "/configs/default.yaml";
  const auto r = run_command(qnav("pipeline " + cfg + " pipeline.environment.min_rooms=9 pipeline.environment.max_rooms=4"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("pipeline.environment.min_rooms: 9 exceeds max_rooms (4)"), std::string::npos) << r.output;
}

TEST(Cli, ConfigsAreFoundOnTheSearchPath) {
  // A bare name resolves against the configs folder, from any working directory.
  const auto r = run_command("cd / && " + qnav("config show base.yaml"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

}  // namespace

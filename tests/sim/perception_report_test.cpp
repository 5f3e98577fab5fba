// `qnav perception` end to end: the ours_greedy config (simulated detector, an oracle) on one
// episode of a one-scene dataset the test generates; the report's files, its oracle mark, and
// views that are deterministic and free.
#include "qnav/evaluation/perception_report.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <sstream>
#include <stdexcept>

#include "../test_util.hpp"
#include "qnav/config/config.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/episode_io.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/environment.hpp"

namespace qnav {
namespace {

namespace fs = std::filesystem;

PluginRegistry& registry() {
  static PluginRegistry r({QNAV_BUILD_PLUGIN_DIR});
  return r;
}

// configs/methods/ours_greedy.yaml on one test scene, its dataset under `root`.
std::string config_text(const fs::path& root) {
  return "defaults: [" + std::string(QNAV_SOURCE_DIR) +
         "/configs/methods/ours_greedy.yaml]\n"
         "dataset:\n  root: '" +
         root.string() +
         "'\n  episodes_per_difficulty: 1\n"
         "pipeline:\n  environment:\n    test_scenes: 1\n    scene_dir: ''\n";
}

// The dataset comes from `qnav dataset` on the same config, so `qnav perception` accepts it.
struct OneEpisodeDataset {
  test::TempDir scratch;
  fs::path config_file;
  std::unique_ptr<Environment> env;
  Dataset dataset;
  OneEpisodeDataset() {
    config_file = scratch.write("perception.yaml", config_text(scratch.path()));
    const auto made = test::run_command(std::string(QNAV_CLI) + " dataset " + config_file.string());
    if (made.exit_code != 0) throw std::runtime_error("qnav dataset failed: " + made.output);
    const Config config = Config::load(config_file);
    const Settings settings = Settings::from_config(config);
    env = registry().create<Environment>(config.stage("pipeline.environment"), settings);
    dataset = read_dataset(dataset_dir(scratch.path(), env->dataset_name(), "test"));
  }
};

OneEpisodeDataset& data() {
  static OneEpisodeDataset d;
  return d;
}

TEST(PerceptionReportCommand, SimulatedDetectorOnOneEpisode) {
  OneEpisodeDataset& d = data();
  ASSERT_FALSE(d.dataset.episodes.empty());
  const fs::path out = d.scratch.path() / "report";
  const auto r = test::run_command(std::string(QNAV_CLI) + " perception " + d.config_file.string() +
                                   " --episodes 1 --frames 4 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("## perception"), std::string::npos) << r.output;  // the config's file stem
  EXPECT_NE(r.output.find("ORACLE: pipeline.detector (simulated) reads simulator ground truth"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("1 episodes, 5 frames"), std::string::npos) << r.output;  // start view + 4
  const std::string md = test::read_file(out / "summary.md");
  EXPECT_NE(md.find("(**ORACLE**: reads the instance masks)"), std::string::npos) << md;
  const std::string csv = test::read_file(out / "perception.csv");
  const size_t overall = csv.find("perception,simulated,1,overall,1,");
  ASSERT_NE(overall, std::string::npos) << csv;
  // An oracle with mild noise finds most of what is present and reports few false boxes.
  std::istringstream row(csv.substr(overall));
  std::vector<std::string> cells;
  for (std::string c; std::getline(row, c, ',') && cells.size() < 11;) cells.push_back(c);
  ASSERT_EQ(cells.size(), 11u);
  EXPECT_GT(std::stoi(cells[5]), 0) << csv;                  // present
  EXPECT_GE(std::stod(cells[7]), 0.4) << csv;                // recall
  EXPECT_GE(std::stod(cells[10].substr(0, 6)), 0.6) << csv;  // precision
  // The goal image's goal object, judged as the episode makes it: one row for the episode, an
  // outcome the report names, and the goal's visible box inside the image.
  EXPECT_NE(md.find("### The goal object of I_g"), std::string::npos) << md;
  const std::string goals = test::read_file(out / "goal_descriptions.csv");
  std::istringstream lines(goals);
  std::string header, line, extra;
  ASSERT_TRUE(std::getline(lines, header)) << goals;
  ASSERT_TRUE(std::getline(lines, line)) << goals;
  EXPECT_FALSE(std::getline(lines, extra)) << goals;  // one episode, one row
  const std::string& id = d.dataset.episodes.front().episode_id;
  EXPECT_EQ(line.rfind("perception," + id + "," + d.dataset.episodes.front().object_category + ",", 0), 0u) << line;
  std::vector<std::string> g;
  std::istringstream gl(line);
  for (std::string c; std::getline(gl, c, ',');) g.push_back(c);
  ASSERT_EQ(g.size(), 15u) << line;
  const std::set<std::string> outcomes = {"correct", "wrong_label", "other_object_goal_detected",
                                          "other_object_goal_missed", "none"};
  EXPECT_TRUE(outcomes.count(g[3])) << line;
  EXPECT_LT(std::stod(g[7]), std::stod(g[9])) << line;  // goal x0 < x1: the goal is visible in I_g
  EXPECT_LE(std::stod(g[9]), 256.0) << line;
}

TEST(PerceptionReportCommand, ViewsAreDeterministicFreeAndSeeTheGoal) {
  OneEpisodeDataset& d = data();
  const Episode& ep = d.dataset.episodes.front();
  d.env->reset(ep);
  const GroundTruth& truth = *d.env->ground_truth();
  PerceptionViewOptions o;
  o.frames = 6;
  int skipped = -1;
  const std::vector<Pose> a = perception_views(ep, truth, o, &skipped), b = perception_views(ep, truth, o);
  ASSERT_EQ(a.size() + skipped, 6u);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(a[i].position.isApprox(b[i].position));
    EXPECT_NEAR(a[i].position.z(), o.flying_height, 1e-9);
    EXPECT_GE(truth.clearance(a[i].position), o.min_clearance);
  }
  // The first half looks at the goal from within goal_max_distance of it.
  for (size_t i = 0; i + skipped < 3 && i < a.size(); ++i) {
    EXPECT_LE(truth.distance_to_instance(ep.goal_object_id, a[i].position), o.goal_max_distance + 1e-9);
    EXPECT_GE(truth.visible_pixels(ep.goal_object_id, a[i]), truth.min_visible_pixels());
  }
}

}  // namespace
}  // namespace qnav

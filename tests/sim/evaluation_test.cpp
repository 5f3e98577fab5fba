// End-to-end evaluation with the real plugins on a tiny generated dataset: oracle SR/SPL, resume after a kill, determinism, recorded errors.
#include <gtest/gtest.h>

#include "../test_util.hpp"

#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "qnav/config/config.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/episode_io.hpp"
#include "qnav/evaluation/evaluator.hpp"
#include "qnav/evaluation/exploration.hpp"
#include "qnav/pipeline.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/environment.hpp"

namespace qnav {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string slurp(const fs::path& f) { return qnav::test::read_file(f); }

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(line);
  return out;
}

PluginRegistry& registry() {
  static PluginRegistry r({QNAV_BUILD_PLUGIN_DIR});
  return r;
}

// `file` (relative to configs/) composed with one test scene, no scene saving, the dataset root
// in `root`, and `extra` YAML lines at the top level.
Config compose(const std::string& file, const fs::path& root, const std::string& extra = "") {
  const std::string yaml = "defaults: [" + std::string(QNAV_SOURCE_DIR) + "/configs/" + file +
                           "]\n"
                           "dataset:\n"
                           "  root: '" + root.string() + "'\n"
                           "pipeline:\n"
                           "  environment:\n"
                           "    test_scenes: 1\n"
                           "    scene_dir: ''\n" +
                           extra;
  return Config::parse(yaml, "evaluation_test.yaml", root);
}

// A dataset of the benchmark environment (one scene, one episode per difficulty), generated and
// written once per process.
struct TinyDataset {
  qnav::test::TempDir scratch;  // removed when the process ends
  fs::path root = scratch.path();
  fs::path dir;
  Dataset dataset;

  TinyDataset() {
    const Config config = compose("benchmark.yaml", root);
    const Settings settings = Settings::from_config(config);
    auto env = registry().create<Environment>(config.stage("pipeline.environment"), settings);
    dir = dataset_dir(root, env->dataset_name(), "test");
    DatasetRequest req;
    req.split = "test";
    req.episodes_per_difficulty = 1;
    req.output_dir = dir;
    req.seed = 0;
    dataset.name = env->dataset_name();
    dataset.split = "test";
    dataset.seed = 0;
    YAML::Emitter e;
    e << config.at("pipeline.environment");
    dataset.environment_config = e.c_str();
    dataset.episodes = env->generate_episodes(req);
    write_dataset(dir, dataset);
    dataset = read_dataset(dir);  // what an evaluation reads
  }
  ~TinyDataset() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
};

TinyDataset& tiny() {
  static TinyDataset d;
  return d;
}

// A built pipeline with the config text a results folder stores.
struct Built {
  Config config;
  std::unique_ptr<Pipeline> pipeline;
  std::string yaml;
  explicit Built(Config c) : config(std::move(c)), pipeline(Pipeline::build(config, registry())), yaml(config.to_yaml()) {}
};

EvaluationReport run(Built& b, const Dataset& d, const fs::path& out, bool pictures = false) {
  EvaluationOptions o;
  o.dataset_dir = tiny().dir;
  o.out_dir = out;
  o.pictures = pictures;
  o.progress = false;
  return evaluate(*b.pipeline, b.yaml, d, o);
}

TEST(Evaluation, OracleSucceedsEverywhere) {
  TinyDataset& t = tiny();
  ASSERT_GE(t.dataset.episodes.size(), 2u);
  Built oracle(compose("baselines/oracle.yaml", t.root));
  const fs::path out = t.root / "results_oracle";
  const EvaluationReport r = run(oracle, t.dataset, out, /*pictures=*/true);
  const int n = static_cast<int>(t.dataset.episodes.size());
  EXPECT_EQ(r.episodes, n);
  EXPECT_EQ(r.run, n);
  EXPECT_EQ(r.resumed, 0);
  EXPECT_EQ(r.errors, 0);
  EXPECT_EQ(r.summary.overall.n, n);
  EXPECT_DOUBLE_EQ(r.summary.overall.sr, 1.0);
  EXPECT_GE(r.summary.overall.spl, 0.95);
  EXPECT_EQ(r.summary.overall.collision_failures, 0);
  // Per episode, from the results folder.
  const auto lines = lines_of(slurp(out / "episodes.jsonl"));
  ASSERT_EQ(static_cast<int>(lines.size()), n);
  for (const auto& line : lines) {
    const EpisodeRecord rec = record_from_json_line(line);
    SCOPED_TRACE(rec.episode_id);
    EXPECT_EQ(rec.termination, Termination::stopped) << rec.reason;
    EXPECT_TRUE(rec.success);
    EXPECT_FALSE(rec.collided);
    EXPECT_LE(rec.final_distance, 1.5);
    EXPECT_GE(rec.final_visible_pixels, 150);
    EXPECT_GT(rec.path_length, 0.0);
    EXPECT_GE(rec.path_length, 0.95 * rec.geodesic_distance - 0.2);  // nobody beats L by much
    EXPECT_NEAR(rec.spl, rec.geodesic_distance / std::max(rec.path_length, rec.geodesic_distance), 1e-9);
    EXPECT_FALSE(rec.trajectory.empty());
    EXPECT_TRUE(fs::exists(out / "pictures" / (rec.episode_id + ".png")));
    // Flight records: time in the air, speeds within the vehicle's 1.1 v_max clamp, and the
    // oracle's true-geometry path keeps more than the body radius from every surface.
    EXPECT_GT(rec.flight_time, 0.0);
    EXPECT_GT(rec.max_speed, 0.0);
    EXPECT_LE(rec.max_speed, 1.1 * 2.0 + 1e-9);
    EXPECT_LE(rec.max_reference_speed, 2.0 + 1e-6);
    EXPECT_GT(rec.min_clearance, 0.2);
    EXPECT_LE(rec.min_clearance, 10.0);
  }
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_TRUE(fs::exists(out / "summary.md"));
  EXPECT_EQ(slurp(out / "config.yaml"), oracle.yaml);
}

TEST(Evaluation, ResumesAfterAKilledRun) {
  TinyDataset& t = tiny();
  ASSERT_GE(t.dataset.episodes.size(), 2u);
  Built oracle(compose("baselines/oracle.yaml", t.root));
  const fs::path out = t.root / "results_resume";
  const fs::path jsonl = out / "episodes.jsonl";
  run(oracle, t.dataset, out);
  const std::string full = slurp(jsonl);
  const size_t end1 = full.find('\n');
  ASSERT_NE(end1, std::string::npos);
  const size_t end2 = full.find('\n', end1 + 1);
  ASSERT_NE(end2, std::string::npos);
  const std::string first_line = full.substr(0, end1 + 1);
  // A run killed while writing the second record: one complete line and half of the next.
  {
    std::ofstream(jsonl, std::ios::binary | std::ios::trunc) << first_line << full.substr(end1 + 1, (end2 - end1) / 2);
  }
  const EvaluationReport r = run(oracle, t.dataset, out);
  const int n = static_cast<int>(t.dataset.episodes.size());
  EXPECT_EQ(r.resumed, 1);
  EXPECT_EQ(r.run, n - 1);
  const std::string after = slurp(jsonl);
  EXPECT_EQ(after.substr(0, first_line.size()), first_line) << "the finished record was rewritten";
  std::map<std::string, int> seen;
  for (const auto& line : lines_of(after)) ++seen[record_from_json_line(line).episode_id];  // every line parses
  ASSERT_EQ(static_cast<int>(seen.size()), n);
  for (const Episode& e : t.dataset.episodes) EXPECT_EQ(seen[e.episode_id], 1) << e.episode_id;
  const json summary = json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(summary.at("overall").at("n").get<int>(), n);
  EXPECT_EQ(r.summary.overall.n, n);
  // Resuming a finished folder runs nothing and changes nothing.
  const EvaluationReport again = run(oracle, t.dataset, out);
  EXPECT_EQ(again.run, 0);
  EXPECT_EQ(again.resumed, n);
  EXPECT_EQ(slurp(jsonl), after);
  // A folder holding another config's results is refused.
  Built other(compose("baselines/oracle.yaml", t.root, "task:\n  step_limit: 7\n"));
  EXPECT_THROW(run(other, t.dataset, out), Error);
  // So is a dataset with the same episode ids but other episodes (one regenerated since).
  Dataset regenerated = t.dataset;
  regenerated.episodes[0].start.position.x() += 0.1;
  EXPECT_THROW(run(oracle, regenerated, out), Error);
  EXPECT_EQ(slurp(jsonl), after);
}

// episodes.jsonl records without the wall-clock time.
std::vector<json> records_without_time(const fs::path& jsonl) {
  std::vector<json> out;
  for (const auto& line : lines_of(slurp(jsonl))) {
    json j = json::parse(line);
    EXPECT_TRUE(j.contains("wall_seconds"));
    j.erase("wall_seconds");
    out.push_back(j);
  }
  return out;
}

TEST(Evaluation, FrontierBaselineIsDeterministic) {
  TinyDataset& t = tiny();
  const std::string limit = "task:\n  step_limit: 8\n";
  Built a(compose("baselines/frontier_nearest.yaml", t.root, limit));
  ASSERT_EQ(a.pipeline->settings.task.step_limit, 8);
  run(a, t.dataset, t.root / "results_frontier_a");
  Built b(compose("baselines/frontier_nearest.yaml", t.root, limit));  // a fresh pipeline
  run(b, t.dataset, t.root / "results_frontier_b");
  const auto ra = records_without_time(t.root / "results_frontier_a" / "episodes.jsonl");
  const auto rb = records_without_time(t.root / "results_frontier_b" / "episodes.jsonl");
  ASSERT_EQ(ra.size(), t.dataset.episodes.size());
  ASSERT_EQ(rb.size(), ra.size());
  bool flew = false;
  for (size_t i = 0; i < ra.size(); ++i) {
    EXPECT_EQ(ra[i], rb[i]) << "record " << i << " differs:\n" << ra[i].dump() << "\n" << rb[i].dump();
    EXPECT_LE(ra[i].at("steps").get<int>(), 8);
    EXPECT_NE(ra[i].at("termination").get<std::string>(), "error") << ra[i].at("reason");
    flew |= ra[i].at("path_length").get<double>() > 0.1;
  }
  EXPECT_TRUE(flew) << "the baseline never moved: the comparison would be trivial";
  // The used pipeline, given the last episode alone, repeats its record: no state carries over
  // from one episode to the next.
  Dataset last = t.dataset;
  last.episodes.erase(last.episodes.begin(), last.episodes.end() - 1);
  run(a, last, t.root / "results_frontier_last");
  const auto rl = records_without_time(t.root / "results_frontier_last" / "episodes.jsonl");
  ASSERT_EQ(rl.size(), 1u);
  EXPECT_EQ(rl[0], ra.back()) << rl[0].dump() << "\n" << ra.back().dump();
}

TEST(Evaluation, ViewpointBaselineWritesMapPicturesPerDecision) {
  TinyDataset& t = tiny();
  // Twelve decisions: with IG counted in frontier cells the first decisions turn in place
  // (the current position sees the cells of every cluster in view, a viewpoint only its own
  // cluster's), then it flies.
  Built b(compose("baselines/frontier_viewpoints.yaml", t.root, "task:\n  step_limit: 12\n"));
  EvaluationOptions o;
  o.dataset_dir = t.dir;
  o.out_dir = t.root / "results_viewpoints";
  o.pictures = true;
  o.map_pictures = "decisions";
  o.progress = false;
  Dataset one = t.dataset;
  one.episodes.resize(1);
  const EvaluationReport r = evaluate(*b.pipeline, b.yaml, one, o);
  ASSERT_EQ(r.run, 1);
  EXPECT_EQ(r.errors, 0);
  const std::string id = one.episodes[0].episode_id;
  EXPECT_TRUE(fs::exists(o.out_dir / "pictures" / (id + ".png")));
  EXPECT_TRUE(fs::exists(o.out_dir / "pictures" / (id + "_map.png")));
  EXPECT_TRUE(fs::exists(o.out_dir / "pictures" / id / "decision_000.png"));
  const auto records = records_without_time(o.out_dir / "episodes.jsonl");
  ASSERT_EQ(records.size(), 1u);
  EXPECT_GT(records[0].at("path_length").get<double>(), 0.0) << records[0].dump();
}

TEST(Exploration, CurvesGrowWithDistanceAndRepeat) {
  TinyDataset& t = tiny();
  ExplorationOptions o;
  o.max_path_length = 6.0;
  o.progress = false;
  std::vector<ExplorationCurve> runs[2];
  for (auto& run : runs) {
    Built b(compose("exploration/viewpoints.yaml", t.root));
    o.pictures = &run == &runs[0];  // a picture of the first run only
    run = run_exploration(*b.pipeline, t.dataset, o);
  }
  ASSERT_EQ(runs[0].size(), 1u);  // one scene
  const ExplorationCurve& c = runs[0][0];
  ASSERT_GT(c.points.size(), 5u);
  EXPECT_GT(c.explorable_voxels, 20000u);  // an apartment's free space at 0.1 m
  for (size_t i = 1; i < c.points.size(); ++i) {
    EXPECT_GE(c.points[i].first, c.points[i - 1].first - 1e-9);
    EXPECT_GE(c.points[i].second, c.points[i - 1].second - 0.02);  // known space only grows (decay is rare)
  }
  EXPECT_GT(c.points.back().second, c.points.front().second + 0.05) << c.termination;
  EXPECT_LE(c.points.back().second, 1.0);
  EXPECT_EQ(c.termination.rfind("error", 0), std::string::npos) << c.termination;
  // Deterministic: the same config gives the same curve (a picture or not).
  ASSERT_EQ(runs[1][0].points.size(), c.points.size());
  for (size_t i = 0; i < c.points.size(); ++i) EXPECT_EQ(runs[1][0].points[i], c.points[i]);
  // The time in the air: the base's 360-degree scan at 90 degrees/s, then the metres at no more
  // than v_max (2 m/s).
  EXPECT_GE(c.flight_time, 4.0 + c.points.back().first / 2.0 - 1e-6);
  EXPECT_EQ(runs[1][0].flight_time, c.flight_time);
  // The picture: the flown path (blue), and the free space never observed (orange), which a
  // run of 6 m leaves in an apartment.
  EXPECT_TRUE(runs[1][0].picture.empty());
  ASSERT_FALSE(c.picture.empty());
  size_t path = 0, unseen = 0;
  for (size_t i = 0; i + 2 < c.picture.data.size(); i += 3) {
    const std::uint8_t* px = &c.picture.data[i];
    path += px[0] == 30 && px[1] == 90 && px[2] == 230;
    unseen += px[0] == 250 && px[1] == 160 && px[2] == 40;
  }
  EXPECT_GT(path, 100u);
  EXPECT_GT(unseen, 1000u);
}

TEST(Exploration, FliesFromTheFirstStartsOfEachScene) {
  TinyDataset& t = tiny();
  ASSERT_GE(t.dataset.episodes.size(), 2u);
  ASSERT_EQ(t.dataset.episodes[0].scene_id, t.dataset.episodes[1].scene_id);
  ExplorationOptions o;
  o.max_path_length = 1.0;
  o.progress = false;
  o.starts_per_scene = 2;
  Built b(compose("exploration/viewpoints.yaml", t.root));
  const std::vector<ExplorationCurve> runs = run_exploration(*b.pipeline, t.dataset, o);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].episode_id, t.dataset.episodes[0].episode_id);
  EXPECT_EQ(runs[1].episode_id, t.dataset.episodes[1].episode_id);
  EXPECT_EQ(runs[1].scene_id, runs[0].scene_id);
  o.starts_per_scene = 0;
  EXPECT_THROW(run_exploration(*b.pipeline, t.dataset, o), ConfigError);
}

TEST(Evaluation, EnvironmentErrorIsRecordedAndTheRestFinish) {
  TinyDataset& t = tiny();
  ASSERT_GE(t.dataset.episodes.size(), 2u);
  Dataset d = t.dataset;
  d.episodes.resize(2);
  Episode bad = d.episodes[0];
  bad.episode_id = "test_missing_goal";
  bad.goal_object_id = 100000;  // no such instance in the scene
  d.episodes.insert(d.episodes.begin() + 1, bad);  // good, bad, good
  Built oracle(compose("baselines/oracle.yaml", t.root));
  const fs::path out = t.root / "results_error";
  EvaluationReport r;
  ASSERT_NO_THROW(r = run(oracle, d, out, /*pictures=*/true));
  EXPECT_EQ(r.errors, 1);
  EXPECT_EQ(r.run, 3);
  const auto lines = lines_of(slurp(out / "episodes.jsonl"));
  ASSERT_EQ(lines.size(), 3u);
  std::map<std::string, EpisodeRecord> by_id;
  for (const auto& line : lines) {
    EpisodeRecord rec = record_from_json_line(line);
    by_id[rec.episode_id] = rec;
  }
  ASSERT_TRUE(by_id.count("test_missing_goal"));
  const EpisodeRecord& e = by_id.at("test_missing_goal");
  EXPECT_EQ(e.termination, Termination::error);
  EXPECT_NE(e.reason.find("test_missing_goal"), std::string::npos) << e.reason;
  EXPECT_FALSE(e.success);
  EXPECT_EQ(e.spl, 0.0);
  for (int i : {0, 2}) {
    const std::string id = d.episodes[i].episode_id;
    ASSERT_TRUE(by_id.count(id)) << id;
    EXPECT_EQ(by_id.at(id).termination, Termination::stopped) << id << ": " << by_id.at(id).reason;
    EXPECT_TRUE(by_id.at(id).success) << id;
  }
  EXPECT_EQ(r.summary.overall.n, 3);
  EXPECT_EQ(r.summary.overall.successes, 2);
}

}  // namespace
}  // namespace qnav

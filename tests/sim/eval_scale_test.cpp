// Evaluation at scale through the `qnav` command, on one generated scene with one episode per
// difficulty: worker processes (eval.workers), shards run through GNU parallel and the Slurm
// script then joined by `qnav merge`, the per-episode time limit, and a worker killed mid-run.
#include <gtest/gtest.h>

#include "../test_util.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "qnav/episode_io.hpp"

namespace qnav {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using qnav::test::CommandResult;
using qnav::test::run_command;

const std::string kQnav = QNAV_CLI;
const std::string kSource = QNAV_SOURCE_DIR;

std::string slurp(const fs::path& f) { return qnav::test::read_file(f); }

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

// The scratch root: a dataset made by `qnav dataset` (one scene, one episode per difficulty),
// shared by the tests of this process.
struct Scratch {
  qnav::test::TempDir dir;
  fs::path root = dir.path();
  Dataset dataset;

  // `parent` (relative to configs/) on this scratch dataset, without pictures, plus `extra`
  // top-level YAML (no dataset:, pipeline: or eval: keys).
  fs::path config(const std::string& name, const std::string& parent, const std::string& extra = "") const {
    return dir.write(name, "defaults: [" + kSource + "/configs/" + parent + "]\n" + common() + extra);
  }
  // The dataset, the environment (plus `stages`, more lines under pipeline:) and no pictures.
  std::string common(const std::string& stages = "") const {
    return "dataset:\n  root: '" + root.string() +
           "'\n  episodes_per_difficulty: 1\n"
           "pipeline:\n  environment:\n    test_scenes: 1\n    scene_dir: ''\n" +
           stages + "eval:\n  pictures: false\n";
  }
  std::vector<std::string> ids() const {
    std::vector<std::string> out;
    for (const auto& e : dataset.episodes) out.push_back(e.episode_id);
    return out;
  }

  Scratch() {
    const fs::path cfg = config("dataset.yaml", "baselines/oracle.yaml");
    const CommandResult r = run_command(kQnav + " dataset " + quoted(cfg));
    if (r.exit_code != 0) throw std::runtime_error("qnav dataset failed:\n" + r.output);
    dataset = read_dataset(root / "apartment" / "test");
  }
};

Scratch& scratch() {
  static Scratch s;
  return s;
}

CommandResult qnav_eval(const fs::path& config, const fs::path& out, const std::string& args = "") {
  return run_command(kQnav + " eval " + quoted(config) + " --out " + quoted(out) + " " + args);
}

// The records of episodes.jsonl, in file order, without the wall-clock time.
std::vector<json> records(const fs::path& dir) {
  std::vector<json> out;
  std::istringstream in(slurp(dir / "episodes.jsonl"));
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    json j = json::parse(line);
    j.erase("wall_seconds");
    out.push_back(j);
  }
  return out;
}

std::map<std::string, json> by_id(const std::vector<json>& rs) {
  std::map<std::string, json> out;
  for (const auto& r : rs) EXPECT_TRUE(out.emplace(r.at("episode_id").get<std::string>(), r).second) << r.dump();
  return out;
}

std::vector<std::string> ids_of(const std::vector<json>& rs) {
  std::vector<std::string> out;
  for (const auto& r : rs) out.push_back(r.at("episode_id").get<std::string>());
  return out;
}

json summary(const fs::path& dir) { return json::parse(slurp(dir / "summary.json")); }

TEST(EvalAtScale, WorkerCountDoesNotChangeTheResults) {
  Scratch& s = scratch();
  ASSERT_EQ(s.dataset.episodes.size(), 3u);
  // A real baseline (map, frontiers, ORB, A*), short: episodes end at the step limit or earlier.
  const fs::path cfg = s.config("frontier.yaml", "baselines/frontier_nearest.yaml", "task:\n  step_limit: 6\n");
  const CommandResult one = qnav_eval(cfg, s.root / "workers_1", "eval.workers=1");
  ASSERT_EQ(one.exit_code, 0) << one.output;
  EXPECT_EQ(one.output.find("worker process"), std::string::npos) << "workers=1 runs in the qnav process";
  const CommandResult two = qnav_eval(cfg, s.root / "workers_2", "eval.workers=2");
  ASSERT_EQ(two.exit_code, 0) << two.output;
  EXPECT_NE(two.output.find("3 run now by 2 worker processes"), std::string::npos) << two.output;
  EXPECT_NE(two.output.find("eval 3/3"), std::string::npos) << "the progress counts every worker's episodes\n"
                                                             << two.output;

  EXPECT_EQ(summary(s.root / "workers_1"), summary(s.root / "workers_2"));
  const auto a = by_id(records(s.root / "workers_1")), b = by_id(records(s.root / "workers_2"));
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), 3u);
  bool flew = false;
  for (const auto& [id, ra] : a) {
    ASSERT_TRUE(b.count(id)) << id;
    EXPECT_EQ(ra, b.at(id)) << id;
    EXPECT_NE(ra.at("termination").get<std::string>(), "error") << ra.at("reason");
    flew |= ra.at("path_length").get<double>() > 0.1;
  }
  EXPECT_TRUE(flew) << "nothing flew: the comparison would be trivial";
}

// Both shards of the oracle run at once through GNU parallel, with pictures (run once per process).
const fs::path& sharded_run() {
  static const fs::path dir = [] {
    Scratch& s = scratch();
    const fs::path cfg = s.config("oracle.yaml", "baselines/oracle.yaml");
    const fs::path out = s.root / "sharded";
    const CommandResult r = run_command("parallel " + kQnav + " eval " + quoted(cfg) + " --out " + quoted(out) +
                                        " --shard {}/2 eval.workers=1 eval.pictures=true ::: 1 2");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return out;
  }();
  return dir;
}

TEST(EvalAtScale, ShardsThroughGnuParallelMergeIntoTheUnshardedRun) {
  Scratch& s = scratch();
  const std::vector<std::string> ids = s.ids();
  ASSERT_EQ(ids.size(), 3u);
  const fs::path cfg = s.config("oracle.yaml", "baselines/oracle.yaml");
  const fs::path whole = s.root / "unsharded";
  const CommandResult u = qnav_eval(cfg, whole, "eval.workers=1 eval.pictures=true");
  ASSERT_EQ(u.exit_code, 0) << u.output;

  const fs::path& out = sharded_run();
  // Every 2nd episode in dataset order: shard 1 the 1st and 3rd, shard 2 the 2nd.
  EXPECT_EQ(ids_of(records(out / "shard_1_of_2")), (std::vector<std::string>{ids[0], ids[2]}));
  EXPECT_EQ(ids_of(records(out / "shard_2_of_2")), (std::vector<std::string>{ids[1]}));

  const CommandResult m =
      run_command(kQnav + " merge " + quoted(out) + " " + quoted(out / "shard_1_of_2") + " " + quoted(out / "shard_2_of_2"));
  ASSERT_EQ(m.exit_code, 0) << m.output;
  EXPECT_EQ(summary(out), summary(whole));
  const auto merged = records(out);
  EXPECT_EQ(ids_of(merged), ids) << "merged records are in the dataset's order";
  const auto w = by_id(records(whole));
  for (const auto& r : merged) {
    const std::string id = r.at("episode_id").get<std::string>();
    EXPECT_EQ(r, w.at(id)) << id;
    EXPECT_TRUE(fs::exists(out / "pictures" / (id + ".png"))) << id;
  }
  // Merging again adds nothing and changes nothing.
  const std::string before = slurp(out / "episodes.jsonl");
  const CommandResult again =
      run_command(kQnav + " merge " + quoted(out) + " " + quoted(out / "shard_2_of_2") + " " + quoted(out / "shard_1_of_2"));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("0 records added"), std::string::npos) << again.output;
  EXPECT_EQ(slurp(out / "episodes.jsonl"), before);
  // A shard that is not K/N with 1 <= K <= N is refused before anything runs.
  for (const std::string bad : {"0/2", "3/2", "1of2", "1/0"}) {
    const CommandResult r = qnav_eval(cfg, s.root / "bad_shard", "--shard " + bad);
    EXPECT_EQ(r.exit_code, 1) << bad;
    EXPECT_NE(r.output.find("--shard " + bad), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(s.root / "bad_shard"));
}

TEST(EvalAtScale, MergeRefusesOtherConfigsMissingShardsAndEpisodesAndOverlaps) {
  Scratch& s = scratch();
  const std::vector<std::string> ids = s.ids();
  const fs::path& out = sharded_run();
  const fs::path one = out / "shard_1_of_2", two = out / "shard_2_of_2";
  auto merge = [&](const fs::path& target, const std::vector<fs::path>& shards) {
    std::string cmd = kQnav + " merge " + quoted(target);
    for (const auto& d : shards) cmd += " " + quoted(d);
    return run_command(cmd);
  };

  // Shard 2 of another config (another step limit), run through the Slurm array script as
  // task 2 of 2 would run it.
  const std::string script = kSource + "/scripts/slurm_eval.sh";
  ASSERT_EQ(run_command("bash -n " + script).exit_code, 0);
  const fs::path other_cfg = s.config("other.yaml", "baselines/oracle.yaml", "task:\n  step_limit: 7\n");
  const CommandResult slurm = run_command("SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_COUNT=2 QNAV=" + kQnav +
                                          " QNAV_OUT=" + quoted(s.root / "other") + " bash " + script + " " +
                                          quoted(other_cfg));
  ASSERT_EQ(slurm.exit_code, 0) << slurm.output;
  EXPECT_NE(slurm.output.find("--shard 2/2"), std::string::npos) << slurm.output;
  const fs::path other = s.root / "other" / "shard_2_of_2";
  ASSERT_EQ(ids_of(records(other)), (std::vector<std::string>{ids[1]}));
  CommandResult r = merge(s.root / "merge_config", {one, other});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find(other.string() + " (shard 2/2): holds results of another config"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(s.root / "merge_config" / "episodes.jsonl")) << "nothing is written before the checks pass";

  // A shard missing altogether.
  r = merge(s.root / "merge_shard", {one});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("shard 2/2 is missing"), std::string::npos) << r.output;

  // A shard that did not finish: shard 1 without its last record.
  const fs::path partial = s.root / "partial" / "shard_1_of_2";
  fs::create_directories(partial.parent_path());
  fs::copy(one, partial, fs::copy_options::recursive);
  {
    const std::string text = slurp(one / "episodes.jsonl");
    std::ofstream(partial / "episodes.jsonl", std::ios::trunc) << text.substr(0, text.find('\n') + 1);
  }
  r = merge(s.root / "merge_partial", {partial, two});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find(partial.string() + " (shard 1/2): no record of episode " + ids[2]), std::string::npos)
      << r.output;

  // An episode in two shards: shard 2 with a record of shard 1 appended.
  const fs::path overlap = s.root / "overlap" / "shard_2_of_2";
  fs::create_directories(overlap.parent_path());
  fs::copy(two, overlap, fs::copy_options::recursive);
  {
    const std::string text = slurp(one / "episodes.jsonl");
    std::ofstream(overlap / "episodes.jsonl", std::ios::app) << text.substr(0, text.find('\n') + 1);
  }
  r = merge(s.root / "merge_overlap", {one, overlap});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("episode " + ids[0] + " is in both " + one.string() + " and " + overlap.string()),
            std::string::npos)
      << r.output;
  for (const char* m : {"merge_shard", "merge_partial", "merge_overlap"})
    EXPECT_FALSE(fs::exists(s.root / m / "episodes.jsonl")) << m;
}

TEST(EvalAtScale, EpisodeTimeLimitIsRecordedAndTheRunFinishes) {
  Scratch& s = scratch();
  const fs::path cfg = s.config("oracle.yaml", "baselines/oracle.yaml");
  const fs::path out = s.root / "time_limit";
  // A millisecond: no episode (scene, goal image, flight) ends in time, so every worker is killed.
  const CommandResult r = qnav_eval(cfg, out, "eval.workers=2 eval.episode_time_limit_s=0.001");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("3 by eval.episode_time_limit_s"), std::string::npos) << r.output;
  const auto rs = by_id(records(out));
  ASSERT_EQ(rs.size(), 3u);
  for (const auto& [id, rec] : rs) {
    EXPECT_EQ(rec.at("termination").get<std::string>(), "time_limit") << id;
    EXPECT_NE(rec.at("reason").get<std::string>().find("eval.episode_time_limit_s"), std::string::npos) << id;
    EXPECT_FALSE(rec.at("success").get<bool>()) << id;
  }
  const json sum = summary(out);
  EXPECT_EQ(sum.at("overall").at("n").get<int>(), 3);
  EXPECT_EQ(sum.at("overall").at("SR").get<double>(), 0.0);
}

TEST(EvalAtScale, AKilledWorkerLosesOnlyItsEpisodeAndARerunFinishesIt) {
  Scratch& s = scratch();
  const fs::path marker = s.root / "crash_marker";
  // The oracle's nodes and planner with a stop criterion whose first decision, in whichever
  // worker gets there first, kills that worker (SIGKILL).
  const fs::path cfg = s.dir.write(
      "crash.yaml", "defaults: [" + kSource + "/configs/benchmark.yaml]\n" +
                        s.common("  node_generators:\n    oracle: {type: oracle_goal, oracle: true}\n"
                                 "  selection_policy: {type: greedy_score}\n"
                                 "  trajectory_planner: {type: oracle_path, oracle: true}\n"
                                 "  stop_criterion: {type: crash_once, marker: '" +
                                 marker.string() + "'}\n"));
  const fs::path out = s.root / "killed";
  const std::string command = "QNAV_PLUGIN_PATH=" + std::string(QNAV_TEST_PLUGIN_ROOT) + "/crash " + kQnav +
                              " eval " + quoted(cfg) + " --out " + quoted(out) + " eval.workers=2";

  const CommandResult first = run_command(command);
  EXPECT_EQ(first.exit_code, 1) << first.output;
  EXPECT_TRUE(fs::exists(marker)) << first.output;
  EXPECT_NE(first.output.find("1 episode without a record"), std::string::npos) << first.output;
  EXPECT_NE(first.output.find("killed by signal 9"), std::string::npos) << first.output;
  const auto after_crash = by_id(records(out));
  ASSERT_EQ(after_crash.size(), 2u) << first.output;
  std::string lost;
  for (const auto& id : s.ids())
    if (!after_crash.count(id)) lost = id;
  ASSERT_FALSE(lost.empty());
  EXPECT_NE(first.output.find(lost + " (worker killed by signal 9"), std::string::npos) << first.output;
  EXPECT_EQ(summary(out).at("overall").at("n").get<int>(), 2);

  const CommandResult rerun = run_command(command);
  ASSERT_EQ(rerun.exit_code, 0) << rerun.output;
  EXPECT_NE(rerun.output.find("3 episodes: 1 run now"), std::string::npos) << rerun.output;
  EXPECT_NE(rerun.output.find("2 resumed"), std::string::npos) << rerun.output;
  const auto all = records(out);
  ASSERT_EQ(all.size(), 3u);
  const auto finished = by_id(all);  // each episode once
  EXPECT_EQ(finished.size(), 3u);
  EXPECT_TRUE(finished.count(lost));
  for (const auto& [id, rec] : after_crash) EXPECT_EQ(finished.at(id), rec) << "a finished record changed: " << id;
  EXPECT_EQ(summary(out).at("overall").at("n").get<int>(), 3);
}

}  // namespace
}  // namespace qnav

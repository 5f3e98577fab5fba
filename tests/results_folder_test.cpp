// The results folder: appended records survive, a torn last line is dropped, configs and
// datasets never mix.
#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>

#include "qnav/error.hpp"
#include "qnav/evaluation/evaluator.hpp"
#include "qnav/evaluation/results_folder.hpp"
#include "test_util.hpp"

#include <nlohmann/json.hpp>

using namespace qnav;

namespace {

EpisodeRecord record(const std::string& id) {
  EpisodeRecord r;
  r.episode_id = id;
  r.scene_id = "scene";
  r.termination = Termination::stopped;
  r.success = true;
  r.stopped = true;
  r.path_length = 3.25;
  r.geodesic_distance = 3.0;
  r.spl = 3.0 / 3.25;
  r.trajectory = {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0.5, 1.25)};
  return r;
}

TEST(ResultsFolder, RecordsRoundTrip) {
  const EpisodeRecord r = record("e1");
  const EpisodeRecord back = record_from_json_line(to_json_line(r));
  EXPECT_EQ(back.episode_id, "e1");
  EXPECT_EQ(back.termination, Termination::stopped);
  EXPECT_DOUBLE_EQ(back.path_length, 3.25);
  ASSERT_EQ(back.trajectory.size(), 2u);
  EXPECT_NEAR(back.trajectory[1].y(), 0.5, 1e-9);
  EXPECT_THROW(record_from_json_line("{\"episode_id\": \"x\"}"), Error);
  EXPECT_THROW(record_from_json_line("{\"episode_id\": \"x\", \"scene"), Error);
}

TEST(ResultsFolder, ResumeSkipsFinishedAndDropsATornLine) {
  test::TempDir d;
  {
    ResultsFolder f(d.path() / "r", "cfg: 1\n");
    f.append(record("e1"));
    f.append(record("e2"));
  }
  const auto jsonl = d.path() / "r" / "episodes.jsonl";
  const std::string complete = test::read_file(jsonl);
  // A run killed while writing its third record.
  const std::string torn = to_json_line(record("e3"));
  std::ofstream(jsonl, std::ios::app) << torn.substr(0, torn.size() / 2);
  ResultsFolder again(d.path() / "r", "cfg: 1\n");
  EXPECT_EQ(again.finished().size(), 2u);
  EXPECT_TRUE(again.is_finished("e1"));
  EXPECT_TRUE(again.is_finished("e2"));
  EXPECT_FALSE(again.is_finished("e3"));
  EXPECT_EQ(again.dropped_lines(), 1u);
  EXPECT_EQ(test::read_file(jsonl), complete);  // truncated back to the complete records
  again.append(record("e3"));
  ResultsFolder third(d.path() / "r", "cfg: 1\n");
  EXPECT_EQ(third.finished().size(), 3u);
}

TEST(ResultsFolder, ACompleteLineThatDoesNotParseIsAnErrorNotATruncation) {
  test::TempDir d;
  {
    ResultsFolder f(d.path() / "r", "cfg: 1\n");
    f.append(record("e1"));
  }
  const auto jsonl = d.path() / "r" / "episodes.jsonl";
  std::ofstream(jsonl, std::ios::app) << "{\"episode_id\": \"e2\"}\n";
  const std::string before = test::read_file(jsonl);
  try {
    ResultsFolder f(d.path() / "r", "cfg: 1\n");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("episodes.jsonl:2"), std::string::npos) << e.what();
  }
  EXPECT_EQ(test::read_file(jsonl), before);  // nothing deleted
}

TEST(ResultsFolder, TheEvalSectionMayDiffer) {
  test::TempDir d;
  {
    ResultsFolder f(d.path() / "r", "a: 1\neval: {max_episodes: 0}\n");
    f.append(record("e1"));
  }
  ResultsFolder subset(d.path() / "r", "a: 1\neval: {max_episodes: 5}\n");
  EXPECT_TRUE(subset.is_finished("e1"));
  EXPECT_THROW(ResultsFolder(d.path() / "r", "a: 2\neval: {max_episodes: 0}\n"), Error);
}

TEST(ResultsFolder, ADifferentConfigIsRefused) {
  test::TempDir d;
  { ResultsFolder f(d.path() / "r", "cfg: 1\n"); }
  try {
    ResultsFolder f(d.path() / "r", "cfg: 2\n");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("holds results of a different config"), std::string::npos) << e.what();
  }
}

TEST(ResultsFolder, SummaryFilesAreWritten) {
  test::TempDir d;
  ResultsFolder f(d.path() / "r", "cfg: 1\n");
  f.append(record("e1"));
  f.write_summary(summarize(f.finished()), "title");
  EXPECT_NE(test::read_file(d.path() / "r" / "summary.json").find("\"overall\""), std::string::npos);
  EXPECT_NE(test::read_file(d.path() / "r" / "summary.md").find("# title"), std::string::npos);
  EXPECT_EQ(test::read_file(d.path() / "r" / "config.yaml"), "cfg: 1\n");
}

}  // namespace

namespace {

Dataset two_episodes(std::uint64_t seed) {
  Dataset d;
  d.name = "apartment";
  d.split = "test";
  d.seed = seed;
  d.episodes_per_difficulty = 1;
  d.episode_settings = {{"camera.width", 256}, {"map.resolution", 0.1}};
  for (const char* id : {"test_easy_000", "test_medium_000"}) {
    Episode e;
    e.episode_id = id;
    e.scene_id = "apartment_test_000";
    e.goal_image = std::string("goal_images/") + id + ".png";
    d.episodes.push_back(e);
  }
  return d;
}

TEST(ResultsFolder, ResumesOnTheSameDataset) {
  test::TempDir d;
  const DatasetStamp stamp = dataset_stamp(two_episodes(0), d.path() / "data");
  {
    ResultsFolder f(d.path() / "r", "cfg: 1\n", &stamp);
    f.append(record("test_easy_000"));
  }
  EXPECT_TRUE(std::filesystem::exists(d.path() / "r" / "dataset.json"));
  // The same episodes read from another folder (a moved dataset) still resume.
  const DatasetStamp moved = dataset_stamp(two_episodes(0), d.path() / "moved");
  ResultsFolder again(d.path() / "r", "cfg: 1\n", &moved);
  EXPECT_TRUE(again.is_finished("test_easy_000"));
}

TEST(ResultsFolder, RecordsOfAnotherDatasetAreRefusedNamingBothAndWhatDiffers) {
  test::TempDir d;
  const DatasetStamp first = dataset_stamp(two_episodes(0), d.path() / "data_a");
  {
    ResultsFolder f(d.path() / "r", "cfg: 1\n", &first);
    f.append(record("test_easy_000"));
  }
  const std::string jsonl = test::read_file(d.path() / "r" / "episodes.jsonl");
  Dataset other = two_episodes(1);
  other.episode_settings["camera.width"] = 128;
  const DatasetStamp second = dataset_stamp(other, d.path() / "data_b");
  try {
    ResultsFolder f(d.path() / "r", "cfg: 1\n", &second);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("holds 1 finished episode of another dataset"), std::string::npos) << m;
    EXPECT_NE(m.find((d.path() / "data_a").string() + " (apartment/test, seed 0, 2 episodes"), std::string::npos) << m;
    EXPECT_NE(m.find((d.path() / "data_b").string() + " (apartment/test, seed 1, 2 episodes"), std::string::npos) << m;
    EXPECT_NE(m.find("what differs: seed 0 -> 1; camera.width 256 -> 128"), std::string::npos) << m;
    EXPECT_NE(m.find("use another --out folder, or delete " + (d.path() / "r").string()), std::string::npos) << m;
  }
  EXPECT_EQ(test::read_file(d.path() / "r" / "episodes.jsonl"), jsonl);  // nothing deleted
}

TEST(ResultsFolder, ARegeneratedDatasetWithTheSameRequestIsRefused) {
  test::TempDir d;
  const DatasetStamp first = dataset_stamp(two_episodes(0), d.path() / "data");
  {
    ResultsFolder f(d.path() / "r", "cfg: 1\n", &first);
    f.append(record("test_easy_000"));
  }
  Dataset regenerated = two_episodes(0);
  regenerated.episodes[0].goal_object_id = 12;  // same ids, another goal
  const DatasetStamp second = dataset_stamp(regenerated, d.path() / "data");
  try {
    ResultsFolder f(d.path() / "r", "cfg: 1\n", &second);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("what differs: the episodes themselves"), std::string::npos) << e.what();
  }
}

TEST(ResultsFolder, AFolderWithoutFinishedRecordsTakesTheNewDataset) {
  test::TempDir d;
  const DatasetStamp first = dataset_stamp(two_episodes(0), d.path() / "data");
  { ResultsFolder f(d.path() / "r", "cfg: 1\n", &first); }
  const DatasetStamp second = dataset_stamp(two_episodes(1), d.path() / "data");
  { ResultsFolder f(d.path() / "r", "cfg: 1\n", &second); }
  EXPECT_NE(test::read_file(d.path() / "r" / "dataset.json").find(second.fingerprint), std::string::npos);
}

TEST(ResultsFolder, RecordsWithoutADatasetStampAreRefused) {
  test::TempDir d;
  {
    ResultsFolder f(d.path() / "r", "cfg: 1\n");  // as an older qnav wrote it
    f.append(record("test_easy_000"));
  }
  const DatasetStamp stamp = dataset_stamp(two_episodes(0), d.path() / "data");
  try {
    ResultsFolder f(d.path() / "r", "cfg: 1\n", &stamp);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no dataset.json"), std::string::npos) << e.what();
  }
}

// The summary of a config that uses oracle plugins names them in both files; one without
// oracles says nothing of them.
TEST(ResultsFolder, SummariesNameTheOracleStages) {
  PluginInfo simulated, oracle_stop, orb;
  simulated.type = "simulated";
  simulated.oracle = true;
  oracle_stop.type = "oracle_success";
  oracle_stop.oracle = true;
  orb.type = "orb";
  std::vector<PipelineEntry> entries(4);
  entries[0].key_path = "pipeline.detector", entries[0].info = &simulated;
  entries[1].key_path = "pipeline.feature_matcher", entries[1].info = &orb;
  entries[2].key_path = "pipeline.stop_criterion", entries[2].info = &oracle_stop;
  entries[3].key_path = "pipeline.environment";  // no info: not checked against the registry
  const std::vector<OracleStage> oracles = oracle_stages(entries);
  ASSERT_EQ(oracles.size(), 2u);
  EXPECT_EQ(oracles[0].key_path, "pipeline.detector");
  EXPECT_EQ(oracles[1].type, "oracle_success");

  test::TempDir d;
  ResultsFolder f(d.path() / "r", "cfg: 1\n");
  f.append(record("e1"));
  Summary s = summarize(f.finished());
  s.oracles = oracles;
  f.write_summary(s, "t");
  const std::string md = test::read_file(d.path() / "r" / "summary.md");
  EXPECT_NE(md.find("ORACLE: pipeline.detector (simulated), pipeline.stop_criterion (oracle_success) read simulator "
                    "ground truth"),
            std::string::npos)
      << md;
  const auto j = nlohmann::json::parse(test::read_file(d.path() / "r" / "summary.json"));
  ASSERT_EQ(j["oracles"].size(), 2u);
  EXPECT_EQ(j["oracles"][0]["key_path"], "pipeline.detector");
  EXPECT_EQ(j["oracles"][0]["type"], "simulated");
  EXPECT_EQ(j["oracles"][1]["key_path"], "pipeline.stop_criterion");

  f.write_summary(summarize(f.finished()), "t");
  EXPECT_EQ(test::read_file(d.path() / "r" / "summary.md").find("ORACLE"), std::string::npos);
  EXPECT_TRUE(nlohmann::json::parse(test::read_file(d.path() / "r" / "summary.json"))["oracles"].empty());
}

}  // namespace

// Two writers into one folder would append every episode twice (seen when two `qnav eval`
// runs were started into one --out folder): the second is refused, naming the folder and the
// holder, and the lock is free again once the first writer is gone.
TEST(ResultsWriterLock, ASecondWriterIsRefusedUntilTheFirstIsGone) {
  test::TempDir d;
  const auto dir = d.path() / "r";
  {
    const ResultsWriterLock first(dir);
    try {
      const ResultsWriterLock second(dir);
      ADD_FAILURE() << "a second writer got the lock";
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(dir.string()), std::string::npos) << what;
      EXPECT_NE(what.find("pid " + std::to_string(::getpid())), std::string::npos) << what;
    }
  }
  EXPECT_NO_THROW(ResultsWriterLock again(dir));
}

// eval.episode_ids picks episodes by id (in the dataset's order, before difficulties and
// max_episodes apply); an id the dataset lacks is refused by name, not evaluated as nothing.
TEST(SelectEpisodes, ByIdThenDifficultyThenCount) {
  Dataset ds;
  for (const char* id : {"test_easy_000", "test_medium_000", "test_hard_000", "test_easy_001", "test_hard_001"}) {
    Episode e;
    e.episode_id = id;
    e.difficulty = difficulty_from_string(std::string(id).substr(5, std::string(id).find('_', 5) - 5));
    ds.episodes.push_back(e);
  }
  EvaluationOptions opt;
  opt.dataset_dir = "data/datasets/apartment/test";
  auto ids = [&] {
    std::vector<std::string> out;
    for (const Episode* e : select_episodes(ds, opt)) out.push_back(e->episode_id);
    return out;
  };
  EXPECT_EQ(ids().size(), 5u);
  opt.episode_ids = {"test_hard_001", "test_easy_000", "test_hard_000"};
  EXPECT_EQ(ids(), (std::vector<std::string>{"test_easy_000", "test_hard_000", "test_hard_001"}));
  opt.difficulties = {Difficulty::hard};
  EXPECT_EQ(ids(), (std::vector<std::string>{"test_hard_000", "test_hard_001"}));
  opt.max_episodes = 1;
  EXPECT_EQ(ids(), (std::vector<std::string>{"test_hard_000"}));
  opt.episode_ids = {"test_hard_000", "test_hard_06"};
  try {
    select_episodes(ds, opt);
    FAIL() << "an unknown episode id must be refused";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("eval.episode_ids: 'test_hard_06' is not an episode"), std::string::npos) << what;
    EXPECT_NE(what.find("data/datasets/apartment/test"), std::string::npos) << what;
  }
}

// The results folder: appended records survive, a torn last line is dropped, configs never mix.
#include <gtest/gtest.h>

#include <fstream>

#include "qnav/error.hpp"
#include "qnav/evaluation/results_folder.hpp"
#include "test_util.hpp"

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

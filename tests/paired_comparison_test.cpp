// qnav/evaluation/paired_comparison.hpp and `qnav compare`: the exact sign test against values
// worked by hand, the pairing (wins, losses, episodes in one folder only, per difficulty), the
// paired bootstrap (covers the mean difference, repeats per seed, tighter than the rows'
// own intervals), and the command on folders the test writes, with its refusals.
#include <gtest/gtest.h>

#include <cmath>

#include "qnav/evaluation/episode_record.hpp"
#include "qnav/evaluation/metrics.hpp"
#include "qnav/evaluation/paired_comparison.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using namespace qnav;

namespace {

EpisodeRecord rec(const std::string& id, Difficulty d, bool success, double spl, const std::string& reason = "") {
  EpisodeRecord r;
  r.episode_id = id;
  r.scene_id = "scene";
  r.difficulty = d;
  r.success = success;
  r.stopped = true;
  r.termination = success ? Termination::stopped : Termination::step_limit;
  r.reason = reason;
  r.spl = spl;
  r.path_length = 10.0;
  return r;
}

}  // namespace

TEST(PairedComparison, TheSignTestIsTheExactBinomialTail) {
  EXPECT_DOUBLE_EQ(sign_test_p_value(0, 0), 1.0);
  EXPECT_NEAR(sign_test_p_value(5, 0), 2.0 / 32.0, 1e-12);     // 2 * (1/2)^5
  EXPECT_NEAR(sign_test_p_value(0, 10), 2.0 / 1024.0, 1e-12);
  EXPECT_NEAR(sign_test_p_value(4, 1), 2.0 * 6.0 / 32.0, 1e-12);  // 2 * (C(5,0) + C(5,1)) / 2^5
  EXPECT_DOUBLE_EQ(sign_test_p_value(3, 3), 1.0);
  EXPECT_DOUBLE_EQ(sign_test_p_value(14, 17), sign_test_p_value(17, 14));
  EXPECT_NEAR(sign_test_p_value(14, 17), 0.720, 1e-3);
  // Large counts stay finite and small.
  const double p = sign_test_p_value(600, 400);
  EXPECT_GT(p, 0.0);
  EXPECT_LT(p, 1e-9);
}

TEST(PairedComparison, PairsByEpisodeAndCountsTheDiscordantOnes) {
  std::vector<EpisodeRecord> a, b;
  // easy: A solves 3, B 1 of the same 3 -> A wins 2.  medium: B wins 1.  hard: both fail.
  a.push_back(rec("e0", Difficulty::easy, true, 0.5));
  b.push_back(rec("e0", Difficulty::easy, true, 0.3));
  a.push_back(rec("e1", Difficulty::easy, true, 0.4));
  b.push_back(rec("e1", Difficulty::easy, false, 0.0, "flight-time budget reached"));
  a.push_back(rec("e2", Difficulty::easy, true, 0.2));
  b.push_back(rec("e2", Difficulty::easy, false, 0.0, "goal object | another chair"));
  a.push_back(rec("m0", Difficulty::medium, false, 0.0, "no action nodes left"));
  b.push_back(rec("m0", Difficulty::medium, true, 0.6));
  a.push_back(rec("h0", Difficulty::hard, false, 0.0));
  b.push_back(rec("h0", Difficulty::hard, false, 0.0));
  a.push_back(rec("only_a", Difficulty::hard, true, 1.0));   // not in B: left out
  b.push_back(rec("only_b", Difficulty::hard, false, 0.0));  // not in A: left out
  a.push_back(rec("e0", Difficulty::easy, false, 0.0));      // a repeated id: the first record counts

  const PairedComparison c = compare_paired(a, b, 1, 500);
  EXPECT_EQ(c.easy.n, 3);
  EXPECT_EQ(c.easy.a_only, 2);
  EXPECT_EQ(c.easy.b_only, 0);
  EXPECT_EQ(c.medium.b_only, 1);
  EXPECT_EQ(c.hard.n, 1);
  EXPECT_EQ(c.overall.n, 5);
  EXPECT_EQ(c.overall.success_a, 3);
  EXPECT_EQ(c.overall.success_b, 2);
  EXPECT_NEAR(c.overall.p_value, sign_test_p_value(2, 1), 1e-12);
  EXPECT_NEAR(c.easy.spl_a, (0.5 + 0.4 + 0.2) / 3, 1e-12);
  EXPECT_NEAR(c.easy.spl_b, 0.1, 1e-12);
  ASSERT_EQ(c.discordant.size(), 3u);
  EXPECT_EQ(c.discordant[0].episode_id, "e1");
  EXPECT_TRUE(c.discordant[0].a_succeeded);
  EXPECT_FALSE(c.discordant[2].a_succeeded);
  EXPECT_NE(c.discordant[0].b_end.find("flight-time budget"), std::string::npos);
  EXPECT_EQ(c.only_a, std::vector<std::string>{"only_a"});
  EXPECT_EQ(c.only_b, std::vector<std::string>{"only_b"});

  const std::string md = paired_comparison_markdown(c, "runs/a", "runs/b", "ORACLE: pipeline.detector", "");
  EXPECT_NE(md.find("**A uses an ORACLE.**"), std::string::npos) << md;
  EXPECT_EQ(md.find("**B uses an ORACLE.**"), std::string::npos) << md;
  EXPECT_NE(md.find("| easy | 3 | 1.00 | 0.33 | 2 | 0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("goal object / another chair"), std::string::npos) << md;  // a cell cannot be split
  EXPECT_NE(md.find("only in A, not compared: only_a"), std::string::npos) << md;
}

TEST(PairedComparison, ThePairedBootstrapCoversTheDifferenceAndRepeats) {
  // 60 episodes: B's SPL is A's minus 0.05 with a little per-episode spread, both spread widely.
  std::vector<EpisodeRecord> a, b;
  for (int i = 0; i < 60; ++i) {
    const double base = 0.2 + 0.6 * ((i * 37) % 60) / 60.0;
    const double shift = 0.05 + 0.02 * ((i % 5) - 2) / 2.0;
    const std::string id = "ep" + std::to_string(i);
    a.push_back(rec(id, static_cast<Difficulty>(i % 3), true, base));
    b.push_back(rec(id, static_cast<Difficulty>(i % 3), true, base - shift));
  }
  const PairedComparison c = compare_paired(a, b, 7, 2000);
  const double diff = c.overall.spl_a - c.overall.spl_b;
  EXPECT_NEAR(diff, 0.05, 1e-9);
  EXPECT_LT(c.overall.spl_difference.lo, diff);
  EXPECT_GT(c.overall.spl_difference.hi, diff);
  EXPECT_GT(c.overall.spl_difference.lo, 0.0);  // paired: the shared spread cancels
  // The rows' own intervals overlap widely: unpaired, the same difference would not show.
  std::vector<double> spl_a, spl_b;
  for (const auto& r : a) spl_a.push_back(r.spl);
  for (const auto& r : b) spl_b.push_back(r.spl);
  EXPECT_LT(mean_interval(spl_a, 0, 1).lo, mean_interval(spl_b, 0, 1).hi);
  const PairedComparison again = compare_paired(a, b, 7, 2000);
  EXPECT_DOUBLE_EQ(again.overall.spl_difference.lo, c.overall.spl_difference.lo);
  EXPECT_DOUBLE_EQ(again.overall.spl_difference.hi, c.overall.spl_difference.hi);
  const PairedComparison other = compare_paired(a, b, 8, 2000);
  EXPECT_NE(other.overall.spl_difference.lo, c.overall.spl_difference.lo);
}

TEST(CompareCommand, ComparesTwoFoldersAndRefusesOthers) {
  const test::TempDir dir;
  const auto folder = [&](const std::string& name, const std::vector<EpisodeRecord>& records,
                          const std::string& fingerprint) {
    std::string lines;
    for (const auto& r : records) lines += to_json_line(r) + "\n";
    dir.write(name + "/episodes.jsonl", lines);
    dir.write(name + "/dataset.json", "{\"fingerprint\": \"" + fingerprint +
                                          "\", \"dir\": \"data\", \"dataset\": \"apartment\", \"split\": \"test\", "
                                          "\"seed\": 0, \"episodes\": 2, \"episode_settings\": {}}\n");
    Summary s = summarize(records);
    if (name == "a") s.oracles = {{"pipeline.detector", "simulated"}};
    dir.write(name + "/summary.json", summary_json(s));
  };
  folder("a", {rec("x", Difficulty::easy, true, 0.5), rec("y", Difficulty::hard, true, 0.4)}, "f1");
  folder("b", {rec("x", Difficulty::easy, false, 0.0), rec("y", Difficulty::hard, true, 0.2)}, "f1");
  folder("c", {rec("x", Difficulty::easy, true, 0.5)}, "f2");
  const std::string cli = std::string("cd '") + dir.path().string() + "' && " + QNAV_CLI + " compare ";

  auto r = test::run_command(cli + "a b --out cmp.md");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("| overall | 2 | 1.00 | 0.50 | 1 | 0 |"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("**A uses an ORACLE.** ORACLE: pipeline.detector (simulated)"), std::string::npos)
      << r.output;
  EXPECT_EQ(test::read_file(dir.path() / "cmp.md"), r.output);
  // The same seed gives the same text.
  EXPECT_EQ(test::run_command(cli + "a b").output, r.output);

  r = test::run_command(cli + "a c");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("different datasets"), std::string::npos) << r.output;
  r = test::run_command(cli + "a missing");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("missing: no such results folder"), std::string::npos) << r.output;
  r = test::run_command(cli + "a");
  EXPECT_EQ(r.exit_code, 2);
  r = test::run_command(cli + "a b --resamples zero");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("needs a number"), std::string::npos) << r.output;
  dir.write("torn/episodes.jsonl", to_json_line(rec("x", Difficulty::easy, true, 0.5)) + "\nnot a record\n");
  r = test::run_command(cli + "a torn");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("episodes.jsonl:2"), std::string::npos) << r.output;
}

// Metrics on hand-made episodes: the SPL formula, SR, CFR, confidence intervals, summary shape.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "qnav/evaluation/metrics.hpp"

using namespace qnav;

namespace {

EpisodeRecord rec(Difficulty d, bool success, bool collided, double L, double P) {
  EpisodeRecord r;
  r.difficulty = d;
  r.success = success;
  r.collided = collided;
  r.termination = collided ? Termination::collision : success ? Termination::stopped : Termination::step_limit;
  r.geodesic_distance = L;
  r.path_length = P;
  r.spl = success_weighted_path_length(success, L, P);
  return r;
}

TEST(Metrics, SplFormula) {
  EXPECT_DOUBLE_EQ(success_weighted_path_length(true, 4.0, 8.0), 0.5);   // L / P when P > L
  EXPECT_DOUBLE_EQ(success_weighted_path_length(true, 4.0, 3.0), 1.0);   // capped: max(P, L)
  EXPECT_DOUBLE_EQ(success_weighted_path_length(false, 4.0, 4.0), 0.0);  // failures count zero
  EXPECT_DOUBLE_EQ(success_weighted_path_length(true, 0.0, 0.0), 1.0);   // already at the goal
}

TEST(Metrics, PerDifficultyAndOverall) {
  const std::vector<EpisodeRecord> rs = {
      rec(Difficulty::easy, true, false, 2.0, 4.0),   // SPL 0.5
      rec(Difficulty::easy, true, false, 3.0, 3.0),   // SPL 1
      rec(Difficulty::easy, false, true, 3.0, 1.0),   // collision failure
      rec(Difficulty::medium, false, false, 5.0, 9.0),
      rec(Difficulty::medium, false, true, 5.0, 2.0),
      rec(Difficulty::hard, true, false, 8.0, 10.0),  // SPL 0.8
  };
  const Summary s = summarize(rs);
  EXPECT_EQ(s.overall.n, 6);
  EXPECT_EQ(s.easy.n, 3);
  EXPECT_EQ(s.medium.n, 2);
  EXPECT_EQ(s.hard.n, 1);
  EXPECT_DOUBLE_EQ(s.easy.sr, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.easy.spl, 1.5 / 3.0);
  EXPECT_DOUBLE_EQ(s.easy.cfr, 1.0);  // its only failure collided
  EXPECT_DOUBLE_EQ(s.medium.sr, 0.0);
  EXPECT_DOUBLE_EQ(s.medium.cfr, 0.5);
  EXPECT_DOUBLE_EQ(s.hard.spl, 0.8);
  EXPECT_DOUBLE_EQ(s.hard.cfr, 0.0);  // nothing failed
  EXPECT_EQ(s.hard.failures, 0);
  EXPECT_DOUBLE_EQ(s.overall.sr, 0.5);
  EXPECT_DOUBLE_EQ(s.overall.spl, (0.5 + 1.0 + 0.8) / 6.0);
  EXPECT_DOUBLE_EQ(s.overall.cfr, 2.0 / 3.0);
}

TEST(Metrics, IntervalsContainTheEstimate) {
  const Interval w = wilson_interval(7, 10);
  EXPECT_LT(w.lo, 0.7);
  EXPECT_GT(w.hi, 0.7);
  EXPECT_NEAR(w.lo, 0.3968, 1e-3);  // Wilson 95% for 7/10
  EXPECT_NEAR(w.hi, 0.8922, 1e-3);
  const Interval none = wilson_interval(0, 0);
  EXPECT_EQ(none.lo, 0.0);
  EXPECT_EQ(none.hi, 0.0);
  const Interval all = wilson_interval(10, 10);
  EXPECT_DOUBLE_EQ(all.hi, 1.0);
  const Interval m = mean_interval({0.2, 0.4, 0.6}, 0.0, 1.0);
  EXPECT_LT(m.lo, 0.4);
  EXPECT_GT(m.hi, 0.4);
  EXPECT_GE(m.lo, 0.0);
}

TEST(Metrics, SummaryJsonHasTheDocumentedShape) {
  const Summary s = summarize({rec(Difficulty::easy, true, false, 2.0, 2.0)});
  const auto j = nlohmann::json::parse(summary_json(s));
  for (const char* split : {"overall", "easy", "medium", "hard"}) {
    ASSERT_TRUE(j.contains(split)) << split;
    for (const char* k : {"n", "SR", "SPL", "CFR"}) EXPECT_TRUE(j[split].contains(k)) << split << "." << k;
  }
  EXPECT_EQ(j["easy"]["n"], 1);
  EXPECT_DOUBLE_EQ(j["easy"]["SR"].get<double>(), 1.0);
  EXPECT_EQ(j["hard"]["n"], 0);
  const std::string md = summary_markdown(s, "t");
  EXPECT_NE(md.find("| easy | 1 | 1.00"), std::string::npos) << md;
}

// Memory columns: means of the end-of-episode memory graph per difficulty and overall, shown
// only when some record has a memory graph.
TEST(Metrics, MemoryColumnsAppearOnlyWithAMemory) {
  std::vector<EpisodeRecord> rs = {rec(Difficulty::easy, true, false, 2.0, 2.0), rec(Difficulty::easy, false, false, 2.0, 3.0),
                                   rec(Difficulty::hard, false, false, 8.0, 9.0)};
  const Summary without = summarize(rs);
  EXPECT_FALSE(without.has_memory);
  EXPECT_EQ(summary_markdown(without, "t").find("object nodes"), std::string::npos);
  rs[0].object_nodes = 10, rs[0].observation_nodes = 20, rs[0].shortcut_triggers = 1;
  rs[1].object_nodes = 30, rs[1].observation_nodes = 40, rs[1].shortcut_triggers = 4;
  rs[2].object_nodes = 7, rs[2].observation_nodes = 9;
  const Summary s = summarize(rs);
  EXPECT_TRUE(s.has_memory);
  EXPECT_DOUBLE_EQ(s.easy.mean_object_nodes, 20.0);
  EXPECT_DOUBLE_EQ(s.easy.mean_observation_nodes, 30.0);
  EXPECT_DOUBLE_EQ(s.easy.mean_shortcut_triggers, 2.5);
  EXPECT_DOUBLE_EQ(s.medium.mean_object_nodes, 0.0);  // no episodes
  EXPECT_DOUBLE_EQ(s.overall.mean_object_nodes, 47.0 / 3);
  EXPECT_DOUBLE_EQ(s.overall.mean_shortcut_triggers, 5.0 / 3);
  const std::string md = summary_markdown(s, "t");
  EXPECT_NE(md.find("| mean path (m) | object nodes | observation nodes | shortcut triggers |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 20.0 | 30.0 | 2.5 |"), std::string::npos) << md;        // easy
  EXPECT_NE(md.find("| 7.0 | 9.0 | 0.0 |"), std::string::npos) << md;          // hard
  EXPECT_NE(md.find("| 15.7 | 23.0 | 1.7 |"), std::string::npos) << md;        // overall
  const auto j = nlohmann::json::parse(summary_json(s));
  EXPECT_DOUBLE_EQ(j["easy"]["mean_object_nodes"].get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(j["overall"]["mean_observation_nodes"].get<double>(), 23.0);
}

TEST(Metrics, FlightTableShowsMeansMaximaAndTheSmallestClearance) {
  std::vector<EpisodeRecord> rs = {rec(Difficulty::easy, true, false, 2.0, 2.0), rec(Difficulty::easy, false, false, 2.0, 3.0),
                                   rec(Difficulty::hard, false, true, 8.0, 9.0)};
  EXPECT_FALSE(summarize(rs).has_flight);
  EXPECT_EQ(summary_markdown(summarize(rs), "t").find("## Flight"), std::string::npos);
  rs[0].flight_time = 10, rs[0].max_speed = 1.5, rs[0].max_acceleration = 2.5, rs[0].min_clearance = 0.4;
  rs[0].max_reference_speed = 1.4, rs[0].max_reference_acceleration = 1.9;
  rs[1].flight_time = 30, rs[1].max_speed = 2.1, rs[1].max_acceleration = 1.0, rs[1].min_clearance = 0.25;
  rs[1].max_reference_speed = 2.0, rs[1].max_reference_acceleration = 2.0;
  rs[2].flight_time = 5, rs[2].max_speed = 0.5, rs[2].min_clearance = -1;  // clearance unknown
  const Summary s = summarize(rs);
  EXPECT_TRUE(s.has_flight);
  EXPECT_DOUBLE_EQ(s.easy.mean_flight_time, 20.0);
  EXPECT_DOUBLE_EQ(s.easy.max_speed, 2.1);
  EXPECT_DOUBLE_EQ(s.easy.max_acceleration, 2.5);
  EXPECT_DOUBLE_EQ(s.easy.max_reference_acceleration, 2.0);
  EXPECT_DOUBLE_EQ(s.easy.min_clearance, 0.25);
  EXPECT_DOUBLE_EQ(s.hard.min_clearance, -1.0);     // no record knows it
  EXPECT_DOUBLE_EQ(s.overall.min_clearance, 0.25);  // unknown ones are skipped, not taken as -1
  EXPECT_DOUBLE_EQ(s.overall.mean_flight_time, 15.0);
  const std::string md = summary_markdown(s, "t");
  EXPECT_NE(md.find("| easy | 20.0 | 2.10 | 2.50 | 2.00 | 2.00 | 0.25 |"), std::string::npos) << md;
  const auto j = nlohmann::json::parse(summary_json(s));
  EXPECT_DOUBLE_EQ(j["overall"]["max_speed"].get<double>(), 2.1);
  // The record's flight fields survive the JSON line round trip.
  const EpisodeRecord back = record_from_json_line(to_json_line(rs[1]));
  EXPECT_DOUBLE_EQ(back.flight_time, 30);
  EXPECT_DOUBLE_EQ(back.max_reference_acceleration, 2.0);
  EXPECT_DOUBLE_EQ(back.min_clearance, 0.25);
}

}  // namespace

#pragma once
// SR, SPL and CFR per difficulty and overall, with 95% confidence intervals.
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "qnav/evaluation/episode_record.hpp"

namespace qnav {

struct Interval {
  double lo = 0.0, hi = 0.0;
};

struct SplitMetrics {
  int n = 0;
  int successes = 0;
  int failures = 0;
  int collision_failures = 0;
  int errors = 0;  // episodes ended by a plugin exception (counted as failures)
  double sr = 0.0;   // successes / n
  double spl = 0.0;  // mean of S_i * L_i / max(P_i, L_i)
  double cfr = 0.0;  // collision failures / failures (0 when nothing failed)
  Interval sr_ci, spl_ci, cfr_ci;
  double mean_path_length = 0.0;
  // The memory graph at the end of an episode, averaged over the split's episodes (paper,
  // "Environment Memory Graph Update"), and the shortcut triggers per episode.
  double mean_object_nodes = 0.0, mean_observation_nodes = 0.0, mean_shortcut_triggers = 0.0;
  // Flight: mean time in the air, the largest speed and acceleration flown and commanded (the
  // references) over the split's episodes, and the smallest clearance to the true geometry
  // (-1 when no record has one).
  double mean_flight_time = 0.0, max_speed = 0.0, max_acceleration = 0.0;
  double max_reference_speed = 0.0, max_reference_acceleration = 0.0;
  double min_clearance = -1.0;
  double mean_flight_interruptions = 0.0;  // flights cut short for a new obstacle, per episode
};

// A pipeline stage whose plugin reads simulator ground truth (PluginInfo::oracle).
struct OracleStage {
  std::string key_path;  // "pipeline.detector"
  std::string type;      // "simulated"
};

struct Summary {
  SplitMetrics overall, easy, medium, hard;
  // True when any record has a memory graph (non-zero node or trigger counts): the tables then
  // show the memory columns.
  bool has_memory = false;
  // True when any record has flight figures (flight_time > 0): the tables then add the flight table.
  bool has_flight = false;
  // The stages of the config that produced the records which read ground truth. Every table
  // names them, so an oracle row is never read as a result of the method alone.
  std::vector<OracleStage> oracles;
  const SplitMetrics& of(Difficulty d) const { return d == Difficulty::easy ? easy : d == Difficulty::medium ? medium : hard; }
};

// Wilson score interval for k successes out of n (z = 1.96); {0, 0} for n = 0.
Interval wilson_interval(int k, int n, double z = 1.96);
// Percentile-bootstrap 95% interval of a mean over groups of observations: `groups` holds each
// group's (sum, count); every resample draws groups.size() of them with replacement from `rng`
// and takes its total sum over its total count; the interval is the 2.5th and 97.5th of
// `resamples` such means. Groups of count 1 are single observations (an episode's SPL
// difference); larger ones keep correlated observations together (a scene's runs). {0, 0} for
// no groups or no resamples.
Interval bootstrap_mean_interval(const std::vector<std::pair<double, double>>& groups, int resamples,
                                 std::mt19937_64& rng);
// Normal-approximation interval of a mean, clamped to [lo, hi].
Interval mean_interval(const std::vector<double>& values, double lo, double hi, double z = 1.96);

Summary summarize(const std::vector<EpisodeRecord>& records);

// "ORACLE: pipeline.detector (simulated), ... read simulator ground truth"; "" without oracles.
std::string oracle_line(const std::vector<OracleStage>& oracles);

// {"overall": {...}, "easy": {"n", "SR", "SPL", "CFR", ...}, "medium": {...}, "hard": {...},
//  "oracles": [{"key_path", "type"}, ...]}
std::string summary_json(const Summary& s);
// The inverse of summary_json, for tools that read finished results folders (`qnav table`).
// has_memory and has_flight are derived from the numbers (non-zero memory means, flight time).
// Throws Error ("<source>: ...") when the text is not such a summary: not JSON, a split or a
// metric missing, a value of the wrong type.
Summary summary_from_json(const std::string& text, const std::string& source);
// A Markdown table of the same numbers, with the ORACLE line when oracles is not empty and the
// memory columns when has_memory.
std::string summary_markdown(const Summary& s, const std::string& title);

}  // namespace qnav

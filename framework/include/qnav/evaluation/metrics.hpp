#pragma once
// SR, SPL and CFR per difficulty and overall, with 95% confidence intervals.
#include <string>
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
};

struct Summary {
  SplitMetrics overall, easy, medium, hard;
  const SplitMetrics& of(Difficulty d) const { return d == Difficulty::easy ? easy : d == Difficulty::medium ? medium : hard; }
};

// Wilson score interval for k successes out of n (z = 1.96); {0, 0} for n = 0.
Interval wilson_interval(int k, int n, double z = 1.96);
// Normal-approximation interval of a mean, clamped to [lo, hi].
Interval mean_interval(const std::vector<double>& values, double lo, double hi, double z = 1.96);

Summary summarize(const std::vector<EpisodeRecord>& records);

// {"overall": {...}, "easy": {"n", "SR", "SPL", "CFR", ...}, "medium": {...}, "hard": {...}}
std::string summary_json(const Summary& s);
// A Markdown table of the same numbers.
std::string summary_markdown(const Summary& s, const std::string& title);

}  // namespace qnav

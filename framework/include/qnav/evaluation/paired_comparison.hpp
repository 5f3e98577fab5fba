#pragma once
// Two results folders compared episode by episode (`qnav compare`). Two configs run on the
// same episodes are paired samples: an episode both solve or both fail says nothing about
// which is better, so the test of a difference in SR is on the discordant episodes alone
// (McNemar's exact test: a two-sided sign test on the episodes one config solves and the other
// does not), and the interval of the SPL difference resamples whole episodes (a paired
// bootstrap). Both are far tighter than comparing the two rows' own intervals, which treat
// the rows as independent samples (docs/tables.md, "Comparing two configs").
#include <cstdint>
#include <string>
#include <vector>

#include "qnav/evaluation/episode_record.hpp"
#include "qnav/evaluation/metrics.hpp"

namespace qnav {

struct PairedSplit {
  int n = 0;                     // episodes in both folders
  int success_a = 0, success_b = 0;
  int a_only = 0, b_only = 0;    // discordant: A succeeded and B did not, and the reverse
  double p_value = 1.0;          // McNemar's exact test on (a_only, b_only), two-sided
  double spl_a = 0.0, spl_b = 0.0;
  Interval spl_difference;       // paired bootstrap 95% interval of mean(SPL_A - SPL_B)
  double sr_a() const { return n ? double(success_a) / n : 0.0; }
  double sr_b() const { return n ? double(success_b) / n : 0.0; }
};

struct DiscordantEpisode {
  std::string episode_id;
  bool a_succeeded = false;       // else B did
  std::string a_end, b_end;       // termination and reason of each
  double a_path = 0.0, b_path = 0.0;
};

struct PairedComparison {
  PairedSplit easy, medium, hard, overall;
  std::vector<DiscordantEpisode> discordant;  // in A's record order
  std::vector<std::string> only_a, only_b;    // episode ids in one folder only (not compared)
  int resamples = 0;
  std::uint64_t seed = 0;
};

// The exact two-sided sign test: the probability, with each discordant episode going either
// way at 1/2, of a split at least as uneven as (wins, losses). 1 for 0 / 0.
double sign_test_p_value(int wins, int losses);

// Pairs the records by episode id. The bootstrap draws `resamples` times (at least 1) from a
// generator seeded by `seed`, so a comparison repeats exactly.
PairedComparison compare_paired(const std::vector<EpisodeRecord>& a, const std::vector<EpisodeRecord>& b,
                                std::uint64_t seed = 0, int resamples = 2000);

// Markdown: a table of the splits (SR of each, wins and losses, p, SPL of each and the
// difference's interval), the ORACLE lines of either side (`oracles_a`, `oracles_b`: "" for
// none), the discordant episodes, and the ids left out.
std::string paired_comparison_markdown(const PairedComparison& c, const std::string& label_a,
                                       const std::string& label_b, const std::string& oracles_a,
                                       const std::string& oracles_b);

}  // namespace qnav

#include "qnav/evaluation/paired_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <random>
#include <set>
#include <sstream>

namespace qnav {

double sign_test_p_value(int wins, int losses) {
  const int n = wins + losses, k = std::min(wins, losses);
  if (n <= 0) return 1.0;
  // 2 * P(X <= k) for X ~ Binomial(n, 1/2), summed in log space (n may be thousands).
  double tail = 0.0;
  for (int i = 0; i <= k; ++i)
    tail += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) - n * std::log(2.0));
  return std::min(1.0, 2.0 * tail);
}

namespace {

struct Pair {
  const EpisodeRecord* a;
  const EpisodeRecord* b;
};

// "termination: reason", fit for a Markdown cell.
std::string end_of(const EpisodeRecord& r) {
  std::string s = to_string(r.termination);
  if (!r.reason.empty()) s += ": " + r.reason;
  std::replace(s.begin(), s.end(), '|', '/');
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

PairedSplit split_of(const std::vector<Pair>& pairs, std::mt19937_64& rng, int resamples) {
  PairedSplit s;
  s.n = static_cast<int>(pairs.size());
  std::vector<std::pair<double, double>> diff;  // each episode's SPL difference, one observation
  for (const Pair& p : pairs) {
    s.success_a += p.a->success, s.success_b += p.b->success;
    s.a_only += p.a->success && !p.b->success;
    s.b_only += p.b->success && !p.a->success;
    s.spl_a += p.a->spl, s.spl_b += p.b->spl;
    diff.push_back({p.a->spl - p.b->spl, 1.0});
  }
  s.p_value = sign_test_p_value(s.a_only, s.b_only);
  if (s.n == 0) return s;
  s.spl_a /= s.n, s.spl_b /= s.n;
  // Paired bootstrap: resample whole episodes, keep each episode's difference.
  s.spl_difference = bootstrap_mean_interval(diff, resamples, rng);
  return s;
}

}  // namespace

PairedComparison compare_paired(const std::vector<EpisodeRecord>& a, const std::vector<EpisodeRecord>& b,
                                std::uint64_t seed, int resamples) {
  PairedComparison c;
  c.resamples = std::max(1, resamples);
  c.seed = seed;
  std::map<std::string, const EpisodeRecord*> by_id;
  for (const auto& r : b) by_id.emplace(r.episode_id, &r);
  std::set<std::string> in_a;
  std::vector<Pair> all, per[3];
  for (const auto& r : a) {
    if (!in_a.insert(r.episode_id).second) continue;
    const auto it = by_id.find(r.episode_id);
    if (it == by_id.end()) {
      c.only_a.push_back(r.episode_id);
      continue;
    }
    const Pair p{&r, it->second};
    all.push_back(p);
    per[static_cast<int>(r.difficulty)].push_back(p);
    if (r.success != it->second->success)
      c.discordant.push_back({r.episode_id, r.success, end_of(r), end_of(*it->second), r.path_length,
                              it->second->path_length});
  }
  for (const auto& r : b)
    if (!in_a.count(r.episode_id)) c.only_b.push_back(r.episode_id);
  std::mt19937_64 rng(seed);
  c.easy = split_of(per[static_cast<int>(Difficulty::easy)], rng, c.resamples);
  c.medium = split_of(per[static_cast<int>(Difficulty::medium)], rng, c.resamples);
  c.hard = split_of(per[static_cast<int>(Difficulty::hard)], rng, c.resamples);
  c.overall = split_of(all, rng, c.resamples);
  return c;
}

std::string paired_comparison_markdown(const PairedComparison& c, const std::string& label_a,
                                       const std::string& label_b, const std::string& oracles_a,
                                       const std::string& oracles_b) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(2);
  os << "# qnav compare: A = " << label_a << ", B = " << label_b << "\n\n";
  if (!oracles_a.empty()) os << "**A uses an ORACLE.** " << oracles_a << "\n\n";
  if (!oracles_b.empty()) os << "**B uses an ORACLE.** " << oracles_b << "\n\n";
  os << "Paired by episode id. A wins: episodes A solves and B does not; p: McNemar's exact test on "
        "the wins and losses (two-sided). SPL difference: mean(SPL_A - SPL_B) with a paired bootstrap "
        "95% interval ("
     << c.resamples << " resamples, seed " << c.seed << ").\n\n";
  os << "| split | n | SR A | SR B | A wins | B wins | p | SPL A | SPL B | SPL A - B [95%] |\n";
  os << "|---|---|---|---|---|---|---|---|---|---|\n";
  const auto row = [&](const char* name, const PairedSplit& s) {
    if (s.n == 0) return;
    os << "| " << name << " | " << s.n << " | " << s.sr_a() << " | " << s.sr_b() << " | " << s.a_only << " | "
       << s.b_only << " | " << std::setprecision(3) << s.p_value << std::setprecision(2) << " | " << s.spl_a << " | "
       << s.spl_b << " | " << (s.spl_a - s.spl_b) << " [" << s.spl_difference.lo << ", " << s.spl_difference.hi
       << "] |\n";
  };
  row("easy", c.easy);
  row("medium", c.medium);
  row("hard", c.hard);
  row("overall", c.overall);
  os << "\n## Episodes with different outcomes (" << c.discordant.size() << ")\n\n";
  if (!c.discordant.empty()) {
    os << "| episode | solved by | A: end | A: path (m) | B: end | B: path (m) |\n|---|---|---|---|---|---|\n";
    os << std::setprecision(1);
    for (const auto& d : c.discordant)
      os << "| " << d.episode_id << " | " << (d.a_succeeded ? "A" : "B") << " | " << d.a_end << " | " << d.a_path
         << " | " << d.b_end << " | " << d.b_path << " |\n";
  }
  const auto list = [&](const char* what, const std::vector<std::string>& ids) {
    if (ids.empty()) return;
    os << "\n" << ids.size() << " episode" << (ids.size() == 1 ? "" : "s") << " only in " << what
       << ", not compared:";
    for (const auto& id : ids) os << " " << id;
    os << "\n";
  };
  list("A", c.only_a);
  list("B", c.only_b);
  return os.str();
}

}  // namespace qnav

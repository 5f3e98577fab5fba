#include "qnav/evaluation/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

namespace qnav {

Interval wilson_interval(int k, int n, double z) {
  if (n <= 0) return {};
  const double p = static_cast<double>(k) / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n)) / (1 + z2 / n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

Interval mean_interval(const std::vector<double>& v, double lo, double hi, double z) {
  if (v.empty()) return {};
  double mean = 0;
  for (double x : v) mean += x;
  mean /= v.size();
  if (v.size() < 2) return {std::clamp(mean, lo, hi), std::clamp(mean, lo, hi)};
  double var = 0;
  for (double x : v) var += (x - mean) * (x - mean);
  var /= (v.size() - 1);
  const double half = z * std::sqrt(var / v.size());
  return {std::clamp(mean - half, lo, hi), std::clamp(mean + half, lo, hi)};
}

namespace {

SplitMetrics metrics_of(const std::vector<const EpisodeRecord*>& rs) {
  SplitMetrics m;
  m.n = static_cast<int>(rs.size());
  std::vector<double> spl;
  double path = 0;
  for (const auto* r : rs) {
    spl.push_back(r->spl);
    path += r->path_length;
    if (r->success) {
      ++m.successes;
    } else {
      ++m.failures;
      if (r->collided) ++m.collision_failures;
      if (r->termination == Termination::error) ++m.errors;
    }
  }
  if (m.n == 0) return m;
  m.sr = static_cast<double>(m.successes) / m.n;
  double sum = 0;
  for (double s : spl) sum += s;
  m.spl = sum / m.n;
  m.cfr = m.failures ? static_cast<double>(m.collision_failures) / m.failures : 0.0;
  m.sr_ci = wilson_interval(m.successes, m.n);
  m.spl_ci = mean_interval(spl, 0.0, 1.0);
  m.cfr_ci = wilson_interval(m.collision_failures, m.failures);
  m.mean_path_length = path / m.n;
  return m;
}

nlohmann::json to_json(const SplitMetrics& m) {
  return {{"n", m.n},
          {"SR", m.sr},
          {"SPL", m.spl},
          {"CFR", m.cfr},
          {"SR_ci95", {m.sr_ci.lo, m.sr_ci.hi}},
          {"SPL_ci95", {m.spl_ci.lo, m.spl_ci.hi}},
          {"CFR_ci95", {m.cfr_ci.lo, m.cfr_ci.hi}},
          {"successes", m.successes},
          {"failures", m.failures},
          {"collision_failures", m.collision_failures},
          {"errors", m.errors},
          {"mean_path_length", m.mean_path_length}};
}

}  // namespace

Summary summarize(const std::vector<EpisodeRecord>& records) {
  std::vector<const EpisodeRecord*> all, by[3];
  for (const auto& r : records) {
    all.push_back(&r);
    by[static_cast<int>(r.difficulty)].push_back(&r);
  }
  Summary s;
  s.overall = metrics_of(all);
  s.easy = metrics_of(by[0]);
  s.medium = metrics_of(by[1]);
  s.hard = metrics_of(by[2]);
  return s;
}

std::string summary_json(const Summary& s) {
  const nlohmann::json j{{"overall", to_json(s.overall)},
                         {"easy", to_json(s.easy)},
                         {"medium", to_json(s.medium)},
                         {"hard", to_json(s.hard)}};
  return j.dump(2) + "\n";
}

std::string summary_markdown(const Summary& s, const std::string& title) {
  std::ostringstream os;
  char buf[256];
  os << "# " << title << "\n\n"
     << "| split | n | SR [95% CI] | SPL [95% CI] | CFR [95% CI] | mean path (m) |\n"
     << "|---|---|---|---|---|---|\n";
  auto row = [&](const char* name, const SplitMetrics& m) {
    std::snprintf(buf, sizeof buf, "| %s | %d | %.2f [%.2f, %.2f] | %.2f [%.2f, %.2f] | %.2f [%.2f, %.2f] | %.1f |\n", name,
                  m.n, m.sr, m.sr_ci.lo, m.sr_ci.hi, m.spl, m.spl_ci.lo, m.spl_ci.hi, m.cfr, m.cfr_ci.lo, m.cfr_ci.hi,
                  m.mean_path_length);
    os << buf;
  };
  row("easy", s.easy);
  row("medium", s.medium);
  row("hard", s.hard);
  row("overall", s.overall);
  os << "\nSR: success (stopped within task.success_distance of the goal instance with it in view).\n"
        "SPL: S * L / max(P, L). CFR: collision failures / failures. Intervals: Wilson (SR, CFR),\n"
        "normal approximation of the mean (SPL).\n";
  return os.str();
}

}  // namespace qnav

#include "qnav/evaluation/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "qnav/error.hpp"

namespace qnav {

Interval wilson_interval(int k, int n, double z) {
  if (n <= 0) return {};
  const double p = static_cast<double>(k) / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n)) / (1 + z2 / n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

Interval bootstrap_mean_interval(const std::vector<std::pair<double, double>>& groups, int resamples,
                                 std::mt19937_64& rng) {
  if (groups.empty() || resamples <= 0) return {};
  std::vector<double> means(static_cast<size_t>(resamples));
  std::uniform_int_distribution<size_t> pick(0, groups.size() - 1);
  for (double& m : means) {
    double sum = 0.0, count = 0.0;
    for (size_t i = 0; i < groups.size(); ++i) {
      const auto& g = groups[pick(rng)];
      sum += g.first;
      count += g.second;
    }
    m = count > 0 ? sum / count : 0.0;
  }
  std::sort(means.begin(), means.end());
  const auto at = [&](double q) {
    return means[std::min(means.size() - 1, static_cast<size_t>(q * static_cast<double>(means.size())))];
  };
  return {at(0.025), at(0.975)};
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
  double path = 0, objects = 0, observations = 0, triggers = 0;
  for (const auto* r : rs) {
    spl.push_back(r->spl);
    path += r->path_length;
    objects += r->object_nodes;
    observations += r->observation_nodes;
    triggers += r->shortcut_triggers;
    m.mean_flight_time += r->flight_time;
    m.mean_flight_interruptions += r->flight_interruptions;
    m.max_speed = std::max(m.max_speed, r->max_speed);
    m.max_acceleration = std::max(m.max_acceleration, r->max_acceleration);
    m.max_reference_speed = std::max(m.max_reference_speed, r->max_reference_speed);
    m.max_reference_acceleration = std::max(m.max_reference_acceleration, r->max_reference_acceleration);
    if (r->min_clearance >= 0 && (m.min_clearance < 0 || r->min_clearance < m.min_clearance))
      m.min_clearance = r->min_clearance;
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
  m.mean_object_nodes = objects / m.n;
  m.mean_observation_nodes = observations / m.n;
  m.mean_shortcut_triggers = triggers / m.n;
  m.mean_flight_time /= m.n;
  m.mean_flight_interruptions /= m.n;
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
          {"mean_path_length", m.mean_path_length},
          {"mean_object_nodes", m.mean_object_nodes},
          {"mean_observation_nodes", m.mean_observation_nodes},
          {"mean_shortcut_triggers", m.mean_shortcut_triggers},
          {"mean_flight_time", m.mean_flight_time},
          {"mean_flight_interruptions", m.mean_flight_interruptions},
          {"max_speed", m.max_speed},
          {"max_acceleration", m.max_acceleration},
          {"max_reference_speed", m.max_reference_speed},
          {"max_reference_acceleration", m.max_reference_acceleration},
          {"min_clearance", m.min_clearance}};
}

}  // namespace

Summary summarize(const std::vector<EpisodeRecord>& records) {
  std::vector<const EpisodeRecord*> all, by[3];
  Summary s;
  for (const auto& r : records) {
    all.push_back(&r);
    by[static_cast<int>(r.difficulty)].push_back(&r);
    if (r.object_nodes != 0 || r.observation_nodes != 0 || r.shortcut_triggers != 0) s.has_memory = true;
    if (r.flight_time > 0) s.has_flight = true;
  }
  s.overall = metrics_of(all);
  s.easy = metrics_of(by[0]);
  s.medium = metrics_of(by[1]);
  s.hard = metrics_of(by[2]);
  return s;
}

std::string oracle_line(const std::vector<OracleStage>& oracles) {
  if (oracles.empty()) return "";
  std::string text = "ORACLE: ";
  for (size_t i = 0; i < oracles.size(); ++i)
    text += (i ? ", " : "") + oracles[i].key_path + " (" + oracles[i].type + ")";
  return text + (oracles.size() == 1 ? " reads" : " read") + " simulator ground truth";
}

std::string summary_json(const Summary& s) {
  nlohmann::json j{{"overall", to_json(s.overall)},
                   {"easy", to_json(s.easy)},
                   {"medium", to_json(s.medium)},
                   {"hard", to_json(s.hard)},
                   {"oracles", nlohmann::json::array()}};
  for (const auto& o : s.oracles) j["oracles"].push_back({{"key_path", o.key_path}, {"type", o.type}});
  return j.dump(2) + "\n";
}

namespace {

// One split of summary_json. The rates, their intervals and the counts are required (a table
// without them would be wrong, not short); the means and flight figures default to a summary
// written before they existed.
SplitMetrics split_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw Error(where + ": not an object");
  SplitMetrics m;
  auto number = [&](const char* key) {
    const auto it = j.find(key);
    if (it == j.end()) throw Error(where + "." + key + ": missing");
    if (!it->is_number()) throw Error(where + "." + key + ": not a number");
    return it->get<double>();
  };
  auto count = [&](const char* key) {
    const auto it = j.find(key);
    if (it == j.end()) throw Error(where + "." + key + ": missing");
    if (!it->is_number_integer()) throw Error(where + "." + key + ": not an integer");
    return it->get<int>();
  };
  auto optional = [&](const char* key, double fallback) {
    const auto it = j.find(key);
    return it != j.end() && it->is_number() ? it->get<double>() : fallback;
  };
  auto interval = [&](const char* key) {
    const auto it = j.find(key);
    if (it == j.end()) throw Error(where + "." + key + ": missing");
    if (!it->is_array() || it->size() != 2 || !(*it)[0].is_number() || !(*it)[1].is_number())
      throw Error(where + "." + key + ": not a [lo, hi] pair of numbers");
    return Interval{(*it)[0].get<double>(), (*it)[1].get<double>()};
  };
  m.n = count("n");
  m.sr = number("SR");
  m.spl = number("SPL");
  m.cfr = number("CFR");
  m.sr_ci = interval("SR_ci95");
  m.spl_ci = interval("SPL_ci95");
  m.cfr_ci = interval("CFR_ci95");
  m.successes = count("successes");
  m.failures = count("failures");
  m.collision_failures = count("collision_failures");
  m.errors = static_cast<int>(optional("errors", 0));
  m.mean_path_length = optional("mean_path_length", 0.0);
  m.mean_object_nodes = optional("mean_object_nodes", 0.0);
  m.mean_observation_nodes = optional("mean_observation_nodes", 0.0);
  m.mean_shortcut_triggers = optional("mean_shortcut_triggers", 0.0);
  m.mean_flight_time = optional("mean_flight_time", 0.0);
  m.mean_flight_interruptions = optional("mean_flight_interruptions", 0.0);
  m.max_speed = optional("max_speed", 0.0);
  m.max_acceleration = optional("max_acceleration", 0.0);
  m.max_reference_speed = optional("max_reference_speed", 0.0);
  m.max_reference_acceleration = optional("max_reference_acceleration", 0.0);
  m.min_clearance = optional("min_clearance", -1.0);
  return m;
}

}  // namespace

Summary summary_from_json(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(source + ": not JSON (" + e.what() + ")");
  }
  if (!j.is_object()) throw Error(source + ": not a summary (a JSON object with overall, easy, medium, hard)");
  Summary s;
  const std::pair<const char*, SplitMetrics*> splits[] = {
      {"overall", &s.overall}, {"easy", &s.easy}, {"medium", &s.medium}, {"hard", &s.hard}};
  for (const auto& [name, m] : splits) {
    if (!j.contains(name)) throw Error(source + ": " + name + ": missing");
    *m = split_from_json(j[name], source + ": " + name);
    s.has_memory = s.has_memory || m->mean_object_nodes != 0 || m->mean_observation_nodes != 0 ||
                   m->mean_shortcut_triggers != 0;
    s.has_flight = s.has_flight || m->mean_flight_time > 0;
  }
  // Required: without the list an oracle run could not be told from one without oracles, and
  // a table would show its numbers unmarked.
  const auto it = j.find("oracles");
  if (it == j.end()) throw Error(source + ": oracles: missing (the stages that read ground truth must be named)");
  if (!it->is_array()) throw Error(source + ": oracles: not a list");
  for (const auto& o : *it) {
    if (!o.is_object() || !o.contains("key_path") || !o["key_path"].is_string() || !o.contains("type") ||
        !o["type"].is_string())
      throw Error(source + ": oracles: each entry needs string key_path and type");
    s.oracles.push_back({o["key_path"].get<std::string>(), o["type"].get<std::string>()});
  }
  return s;
}

std::string summary_markdown(const Summary& s, const std::string& title) {
  std::ostringstream os;
  char buf[256];
  os << "# " << title << "\n\n";
  if (!s.oracles.empty()) os << "**" << oracle_line(s.oracles) << ".**\n\n";
  os << "| split | n | SR [95% CI] | SPL [95% CI] | CFR [95% CI] | mean path (m) |"
     << (s.has_memory ? " object nodes | observation nodes | shortcut triggers |" : "") << "\n"
     << "|---|---|---|---|---|---|" << (s.has_memory ? "---|---|---|" : "") << "\n";
  auto row = [&](const char* name, const SplitMetrics& m) {
    std::snprintf(buf, sizeof buf, "| %s | %d | %.2f [%.2f, %.2f] | %.2f [%.2f, %.2f] | %.2f [%.2f, %.2f] | %.1f |", name,
                  m.n, m.sr, m.sr_ci.lo, m.sr_ci.hi, m.spl, m.spl_ci.lo, m.spl_ci.hi, m.cfr, m.cfr_ci.lo, m.cfr_ci.hi,
                  m.mean_path_length);
    os << buf;
    if (s.has_memory) {
      std::snprintf(buf, sizeof buf, " %.1f | %.1f | %.1f |", m.mean_object_nodes, m.mean_observation_nodes,
                    m.mean_shortcut_triggers);
      os << buf;
    }
    os << "\n";
  };
  row("easy", s.easy);
  row("medium", s.medium);
  row("hard", s.hard);
  row("overall", s.overall);
  os << "\nSR: success (stopped within task.success_distance of the goal instance with it in view).\n"
        "SPL: S * L / max(P, L). CFR: collision failures / failures. Intervals: Wilson (SR, CFR),\n"
        "normal approximation of the mean (SPL).\n";
  if (s.has_memory)
    os << "Memory columns: object and observation nodes of the memory graph at the end of an episode,\n"
          "and shortcut triggers (goal matches that named a suspected object), means per episode.\n";
  if (s.has_flight) {
    os << "\n## Flight\n\n"
       << "| split | mean flight time (s) | max speed (m/s) | max acceleration (m/s^2) | max reference speed | "
          "max reference acceleration | min clearance (m) | replans in flight |\n"
       << "|---|---|---|---|---|---|---|---|\n";
    auto flight = [&](const char* name, const SplitMetrics& m) {
      std::snprintf(buf, sizeof buf, "| %s | %.1f | %.2f | %.2f | %.2f | %.2f | %.2f | %.1f |\n", name, m.mean_flight_time,
                    m.max_speed, m.max_acceleration, m.max_reference_speed, m.max_reference_acceleration, m.min_clearance,
                    m.mean_flight_interruptions);
      os << buf;
    };
    flight("easy", s.easy);
    flight("medium", s.medium);
    flight("hard", s.hard);
    flight("overall", s.overall);
    os << "\nFlown: the vehicle's own state (the tracking model). Reference: the planners' output up to\n"
          "each commit time. Clearance: the flown path's smallest distance to the true geometry (body\n"
          "centre to surface; the body radius is agent.body_radius); ground truth, evaluator side.\n"
          "Replans in flight: flights the planner cut short for a new obstacle on their rest, per episode.\n";
  }
  return os.str();
}

}  // namespace qnav

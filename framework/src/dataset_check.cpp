#include "qnav/dataset_check.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <yaml-cpp/yaml.h>

namespace qnav {

namespace {
constexpr const char* kNotRecorded = "(not recorded)";
// The shortest text that reads back as `v`, so two values that differ never print the same.
std::string number_text(double v) {
  if (std::abs(v) < 1e15 && v == std::floor(v)) return std::to_string(static_cast<long long>(v));
  char text[40];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(text, sizeof(text), "%.*g", digits, v);
    if (std::strtod(text, nullptr) == v) break;
  }
  return text;
}
// The environment section on one line (flow style), so the message can show both.
std::string one_line_yaml(const std::string& text) {
  try {
    YAML::Emitter e;
    e.SetMapFormat(YAML::Flow);
    e.SetSeqFormat(YAML::Flow);
    e << YAML::Load(text);
    return e.c_str();
  } catch (const YAML::Exception&) {
    return text;
  }
}
}  // namespace

std::string dataset_environment_yaml(const YAML::Node& environment, const ParamList& parameters) {
  YAML::Node env = YAML::Clone(environment);
  if (env.IsMap())
    for (const ParamSpec& p : parameters)
      if (!p.in_dataset_record) env.remove(p.name);
  YAML::Emitter e;
  e << env;
  return e.c_str();
}

std::map<std::string, double> episode_settings(const Settings& s) {
  return {
      {"camera.width", s.camera.width},
      {"camera.height", s.camera.height},
      {"camera.hfov_deg", s.camera.hfov_deg},
      {"camera.vfov_deg", s.camera.vfov_deg},
      {"camera.min_depth", s.camera.min_depth},
      {"camera.max_depth", s.camera.max_depth},
      {"agent.body_radius", s.agent.body_radius},
      {"map.resolution", s.map.resolution},
      {"task.success_distance", s.task.success_distance},
  };
}

std::vector<DatasetMismatch> dataset_mismatches(const Dataset& d, const Settings& s,
                                                const std::string& environment_yaml) {
  std::vector<DatasetMismatch> out;
  if (d.seed != static_cast<std::uint64_t>(s.seed))
    out.push_back({"seed", std::to_string(d.seed), std::to_string(s.seed)});
  if (d.episodes_per_difficulty != s.dataset.episodes_per_difficulty)
    out.push_back({"dataset.episodes_per_difficulty", std::to_string(d.episodes_per_difficulty),
                   std::to_string(s.dataset.episodes_per_difficulty)});
  if (!d.environment_config.empty() && d.environment_config != environment_yaml)
    out.push_back({"pipeline.environment", one_line_yaml(d.environment_config), one_line_yaml(environment_yaml)});
  for (const auto& [key, value] : episode_settings(s)) {
    const auto it = d.episode_settings.find(key);
    if (it == d.episode_settings.end())
      out.push_back({key, kNotRecorded, number_text(value)});
    else if (it->second != value)
      out.push_back({key, number_text(it->second), number_text(value)});
  }
  return out;
}

std::string dataset_mismatch_message(const std::filesystem::path& dir, const std::string& config_file,
                                     const std::vector<DatasetMismatch>& mismatches) {
  if (mismatches.empty()) return "";
  std::string m = (dir / "episodes.json").string() + ": generated with other settings than " + config_file + ": ";
  for (size_t i = 0; i < mismatches.size(); ++i) {
    const DatasetMismatch& x = mismatches[i];
    m += i ? "; " : "";
    if (x.dataset_value == kNotRecorded)
      m += x.key + " is not recorded in the dataset (written by an older qnav) but " + x.config_value +
           " in the config";
    else
      m += x.key + " is " + x.dataset_value + " in the dataset but " + x.config_value + " in the config";
  }
  return m + "; regenerate it with 'qnav dataset " + config_file +
         " --force' (with the same overrides) or point dataset.root elsewhere";
}

}  // namespace qnav

#include "qnav/episode_io.hpp"

#include <algorithm>
#include <cstdio>
#include <random>
#include <fstream>
#include <nlohmann/json.hpp>

#include "qnav/error.hpp"

namespace qnav {

using nlohmann::json;

namespace {

json vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
// habitat stores rotations as [x, y, z, w]
json quat(const Eigen::Quaterniond& q) { return json::array({q.x(), q.y(), q.z(), q.w()}); }

Eigen::Vector3d read_vec3(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) throw Error(where + ": expected [x, y, z]");
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}
Eigen::Quaterniond read_quat(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 4) throw Error(where + ": expected [x, y, z, w]");
  Eigen::Quaterniond q(j[3].get<double>(), j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
  if (std::abs(q.norm() - 1.0) > 1e-3) throw Error(where + ": rotation is not a unit quaternion");
  return q.normalized();
}

json to_json(const Episode& e) {
  return json{{"episode_id", e.episode_id},
              {"scene_id", e.scene_id},
              {"start_position", vec3(e.start.position)},
              {"start_rotation", quat(e.start.orientation)},
              {"goal_object_id", e.goal_object_id},
              {"object_category", e.object_category},
              {"geodesic_distance", e.geodesic_distance},
              {"euclidean_distance", e.euclidean_distance},
              {"difficulty", to_string(e.difficulty)},
              {"goal_image", e.goal_image},
              {"goal_camera_position", vec3(e.goal_camera_pose.position)},
              {"goal_camera_rotation", quat(e.goal_camera_pose.orientation)}};
}

Episode from_json(const json& j, const std::string& where) {
  auto field = [&](const char* name) -> const json& {
    if (!j.contains(name)) throw Error(where + ": missing field '" + name + "'");
    return j.at(name);
  };
  try {
    Episode e;
    e.episode_id = field("episode_id").get<std::string>();
    e.scene_id = field("scene_id").get<std::string>();
    e.start.position = read_vec3(field("start_position"), where + ".start_position");
    e.start.orientation = read_quat(field("start_rotation"), where + ".start_rotation");
    e.goal_object_id = field("goal_object_id").get<int>();
    e.object_category = field("object_category").get<std::string>();
    e.geodesic_distance = field("geodesic_distance").get<double>();
    e.euclidean_distance = field("euclidean_distance").get<double>();
    e.difficulty = difficulty_from_string(field("difficulty").get<std::string>());
    e.goal_image = field("goal_image").get<std::string>();
    e.goal_camera_pose.position = read_vec3(field("goal_camera_position"), where + ".goal_camera_position");
    e.goal_camera_pose.orientation = read_quat(field("goal_camera_rotation"), where + ".goal_camera_rotation");
    return e;
  } catch (const json::exception& ex) {
    throw Error(where + ": " + ex.what());
  }
}

}  // namespace

std::filesystem::path dataset_dir(const std::filesystem::path& root, const std::string& name, const std::string& split) {
  return root / name / split;
}

namespace {
json dataset_json(const Dataset& d) {
  json j{{"dataset", d.name},
         {"split", d.split},
         {"seed", d.seed},
         {"environment_config", d.environment_config},
         {"episodes_per_difficulty", d.episodes_per_difficulty},
         {"episode_settings", json::object()},
         {"episodes", json::array()}};
  for (const auto& [key, value] : d.episode_settings) j["episode_settings"][key] = value;
  for (const auto& e : d.episodes) j["episodes"].push_back(to_json(e));
  return j;
}

// Numbers at 9 significant digits: a read normalises quaternions, which may move their last
// bits, and the fingerprint of a dataset must not change by being written and read back.
void canonical_text(const json& j, std::string& out) {
  if (j.is_object()) {
    out += '{';
    for (const auto& [key, value] : j.items()) {  // nlohmann keeps object keys sorted
      out += json(key).dump() + ':';
      canonical_text(value, out);
      out += ',';
    }
    out += '}';
  } else if (j.is_array()) {
    out += '[';
    for (const auto& value : j) {
      canonical_text(value, out);
      out += ',';
    }
    out += ']';
  } else if (j.is_number_float()) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.9g", j.get<double>());
    out += text;
  } else {
    out += j.dump();
  }
}
}  // namespace

std::string dataset_fingerprint(const Dataset& d) {
  std::string text;
  canonical_text(dataset_json(d), text);
  std::uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a, 64 bit: stable across compilers and runs
  for (const unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

void write_dataset(const std::filesystem::path& dir, const Dataset& d) {
  std::filesystem::create_directories(dir);
  const json j = dataset_json(d);
  const auto file = dir / "episodes.json";
  const auto tmp = dir / "episodes.json.tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw Error(tmp.string() + ": cannot write");
    out << j.dump(1) << "\n";
  }
  std::filesystem::rename(tmp, file);  // never leave a half-written dataset behind
}

Dataset read_dataset(const std::filesystem::path& dir) {
  const auto file = dir / "episodes.json";
  std::ifstream in(file);
  if (!in) throw Error(file.string() + ": no episode dataset here (generate one with 'qnav dataset CONFIG')");
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    throw Error(file.string() + ": not valid JSON: " + e.what());
  }
  Dataset d;
  try {
    d.name = j.at("dataset").get<std::string>();
    d.split = j.at("split").get<std::string>();
    d.seed = j.value("seed", std::uint64_t{0});
    d.environment_config = j.value("environment_config", std::string());
    d.episodes_per_difficulty = j.value("episodes_per_difficulty", 0);
    if (j.contains("episode_settings"))
      for (const auto& [key, value] : j.at("episode_settings").items()) d.episode_settings[key] = value.get<double>();
    const json& eps = j.at("episodes");
    for (size_t i = 0; i < eps.size(); ++i)
      d.episodes.push_back(from_json(eps[i], file.string() + ": episodes[" + std::to_string(i) + "]"));
  } catch (const json::exception& e) {
    throw Error(file.string() + ": " + e.what());
  }
  return d;
}

std::vector<std::string> held_out_scenes(std::vector<std::string> scenes, double fraction, std::uint64_t seed) {
  std::sort(scenes.begin(), scenes.end());
  scenes.erase(std::unique(scenes.begin(), scenes.end()), scenes.end());
  std::mt19937_64 rng(seed);
  std::shuffle(scenes.begin(), scenes.end(), rng);
  const int n = scenes.size() < 2 ? 0 : std::max(1, static_cast<int>(fraction * scenes.size() + 0.5));
  scenes.resize(static_cast<size_t>(n));
  std::sort(scenes.begin(), scenes.end());
  return scenes;
}

}  // namespace qnav

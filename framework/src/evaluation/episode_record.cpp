#include "qnav/evaluation/episode_record.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "qnav/error.hpp"

namespace qnav {

using nlohmann::json;

namespace {
// In the order of the enum.
const char* const kTerminations[] = {"stopped",         "collision", "step_limit", "no_action_nodes",
                                     "planning_failed", "error",     "time_limit"};
constexpr int kTerminationCount = static_cast<int>(sizeof(kTerminations) / sizeof(kTerminations[0]));
static_assert(kTerminationCount == static_cast<int>(Termination::time_limit) + 1, "a termination without its name");
}

const char* to_string(Termination t) { return kTerminations[static_cast<int>(t)]; }

Termination termination_from_string(const std::string& s) {
  for (int i = 0; i < kTerminationCount; ++i)
    if (s == kTerminations[i]) return static_cast<Termination>(i);
  throw Error("unknown termination '" + s + "'");
}

double success_weighted_path_length(bool success, double L, double P) {
  if (!success) return 0.0;
  const double denom = std::max(P, L);
  return denom > 0.0 ? L / denom : 1.0;
}

std::string to_json_line(const EpisodeRecord& r) {
  json traj = json::array();
  for (const auto& p : r.trajectory) {
    // centimetres are plenty for pictures and keep the file small
    traj.push_back(json::array({std::round(p.x() * 100) / 100, std::round(p.y() * 100) / 100, std::round(p.z() * 100) / 100}));
  }
  const auto& q = r.final_pose.orientation;
  json j{{"episode_id", r.episode_id},
         {"scene_id", r.scene_id},
         {"difficulty", to_string(r.difficulty)},
         {"goal_object_id", r.goal_object_id},
         {"object_category", r.object_category},
         {"termination", to_string(r.termination)},
         {"reason", r.reason},
         {"stopped", r.stopped},
         {"collided", r.collided},
         {"success", r.success},
         {"steps", r.steps},
         {"frames", r.frames},
         {"path_length", r.path_length},
         {"geodesic_distance", r.geodesic_distance},
         {"spl", r.spl},
         {"final_distance", r.final_distance},
         {"final_visible_pixels", r.final_visible_pixels},
         {"final_position", {r.final_pose.position.x(), r.final_pose.position.y(), r.final_pose.position.z()}},
         {"final_rotation", {q.x(), q.y(), q.z(), q.w()}},
         {"wall_seconds", r.wall_seconds},
         {"object_nodes", r.object_nodes},
         {"observation_nodes", r.observation_nodes},
         {"shortcut_triggers", r.shortcut_triggers},
         {"flight_time", r.flight_time},
         {"max_speed", r.max_speed},
         {"max_acceleration", r.max_acceleration},
         {"max_reference_speed", r.max_reference_speed},
         {"max_reference_acceleration", r.max_reference_acceleration},
         {"min_clearance", r.min_clearance},
         {"flight_interruptions", r.flight_interruptions},
         {"trajectory", traj}};
  return j.dump();
}

EpisodeRecord record_from_json_line(const std::string& line) {
  try {
    const json j = json::parse(line);
    EpisodeRecord r;
    r.episode_id = j.at("episode_id").get<std::string>();
    r.scene_id = j.at("scene_id").get<std::string>();
    r.difficulty = difficulty_from_string(j.at("difficulty").get<std::string>());
    r.goal_object_id = j.at("goal_object_id").get<int>();
    r.object_category = j.at("object_category").get<std::string>();
    r.termination = termination_from_string(j.at("termination").get<std::string>());
    r.reason = j.at("reason").get<std::string>();
    r.stopped = j.at("stopped").get<bool>();
    r.collided = j.at("collided").get<bool>();
    r.success = j.at("success").get<bool>();
    r.steps = j.at("steps").get<int>();
    r.frames = j.at("frames").get<int>();
    r.path_length = j.at("path_length").get<double>();
    r.geodesic_distance = j.at("geodesic_distance").get<double>();
    r.spl = j.at("spl").get<double>();
    r.final_distance = j.at("final_distance").get<double>();
    r.final_visible_pixels = j.at("final_visible_pixels").get<int>();
    const auto& p = j.at("final_position");
    r.final_pose.position = Eigen::Vector3d(p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>());
    const auto& q = j.at("final_rotation");
    r.final_pose.orientation =
        Eigen::Quaterniond(q.at(3).get<double>(), q.at(0).get<double>(), q.at(1).get<double>(), q.at(2).get<double>());
    r.wall_seconds = j.at("wall_seconds").get<double>();
    // Records written before the memory graph existed have no memory counts.
    r.object_nodes = j.value("object_nodes", 0);
    r.observation_nodes = j.value("observation_nodes", 0);
    r.shortcut_triggers = j.value("shortcut_triggers", 0);
    // ... and records written before flight records existed no flight figures.
    r.flight_time = j.value("flight_time", 0.0);
    r.max_speed = j.value("max_speed", 0.0);
    r.max_acceleration = j.value("max_acceleration", 0.0);
    r.max_reference_speed = j.value("max_reference_speed", 0.0);
    r.max_reference_acceleration = j.value("max_reference_acceleration", 0.0);
    r.min_clearance = j.value("min_clearance", -1.0);
    r.flight_interruptions = j.value("flight_interruptions", 0);
    for (const auto& t : j.at("trajectory"))
      r.trajectory.emplace_back(t.at(0).get<double>(), t.at(1).get<double>(), t.at(2).get<double>());
    return r;
  } catch (const json::exception& e) {
    throw Error(std::string("not a complete episode record: ") + e.what());
  }
}

}  // namespace qnav

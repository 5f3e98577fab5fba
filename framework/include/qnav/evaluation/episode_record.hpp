#pragma once
// What the evaluator records for one finished episode (one line of episodes.jsonl).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "qnav/types/episode.hpp"
#include "qnav/types/pose.hpp"

namespace qnav {

// Why an episode ended.
enum class Termination {
  stopped,          // the stop criterion fired (success is judged by the evaluator)
  collision,        // the body touched the scene
  step_limit,       // task.step_limit decisions without stopping
  no_action_nodes,  // the node generators had nothing left to offer
  planning_failed,  // the planner found no trajectory too many times in a row
  error,            // a plugin threw; `reason` holds the message
  time_limit,       // eval.episode_time_limit_s passed: the evaluator killed the worker running it
};
const char* to_string(Termination t);
Termination termination_from_string(const std::string& s);

struct EpisodeRecord {
  std::string episode_id, scene_id;
  Difficulty difficulty = Difficulty::easy;
  int goal_object_id = -1;
  std::string object_category;
  Termination termination = Termination::error;
  std::string reason;
  bool stopped = false, collided = false, success = false;
  int steps = 0;                   // decisions taken
  int frames = 0;                  // observations integrated
  double path_length = 0.0;        // P, metres flown
  double geodesic_distance = 0.0;  // L
  double spl = 0.0;                // S * L / max(P, L)
  double final_distance = -1.0;    // to the goal instance's box, metres (-1 unknown)
  int final_visible_pixels = 0;    // goal pixels in the final observation
  Pose final_pose;
  std::vector<Eigen::Vector3d> trajectory;  // flown positions at the camera rate
  double wall_seconds = 0.0;
  // The memory graph at the end of the episode, and shortcut triggers (0 without memory).
  int object_nodes = 0, observation_nodes = 0, shortcut_triggers = 0;
  // Flight: time in the air, the vehicle's largest speed and acceleration, the references'
  // (planner output up to each commit time), and the smallest distance between the flown path
  // and the true geometry (evaluator side, ground truth; -1 unknown).
  double flight_time = 0.0, max_speed = 0.0, max_acceleration = 0.0;
  double max_reference_speed = 0.0, max_reference_acceleration = 0.0;
  double min_clearance = -1.0;
  int flight_interruptions = 0;  // flights cut short for a new obstacle on their rest (replanned)
};

// Paper, "Evaluation Metrics": SPL_i = S_i * L_i / max(P_i, L_i).
double success_weighted_path_length(bool success, double optimal_length, double path_length);

std::string to_json_line(const EpisodeRecord& r);
// Throws Error if `line` is not a complete record.
EpisodeRecord record_from_json_line(const std::string& line);

}  // namespace qnav

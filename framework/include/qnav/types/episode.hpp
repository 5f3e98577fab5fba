#pragma once
// One InstanceImageNav episode, with habitat InstanceImageNav-like fields
// (episode_id, scene_id, start_position, start_rotation, goal_object_id, object_category,
// geodesic and euclidean distance, difficulty, goal image and its camera pose).
#include <string>

#include "qnav/types/pose.hpp"

namespace qnav {

// Paper, "Episode Settings": by Euclidean start-goal distance.
enum class Difficulty { easy, medium, hard };
const char* to_string(Difficulty d);
Difficulty difficulty_from_string(const std::string& s);  // throws Error for an unknown name
// Easy 1.5-4.5 m, Medium 4.5-7 m, Hard > 7 m; distances below 1.5 m have no bin (returns false).
bool difficulty_of(double euclidean_distance, Difficulty& out);

struct Episode {
  std::string episode_id;
  std::string scene_id;
  Pose start;                       // start_position + start_rotation (random yaw, level)
  int goal_object_id = -1;
  std::string object_category;
  double geodesic_distance = 0.0;   // L: shortest collision-free path to the nearest success pose
  double euclidean_distance = 0.0;  // start to the goal instance's centre
  Difficulty difficulty = Difficulty::easy;
  std::string goal_image;           // PNG path, relative to the dataset folder
  Pose goal_camera_pose;            // where the goal image was taken
};

}  // namespace qnav

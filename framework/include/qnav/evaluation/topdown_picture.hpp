#pragma once
// The per-episode picture (paper, Fig. 2, right column): the floor plan and obstacles seen
// from above with the flown path, start (green), goal instance (red) and final pose (arrow),
// beside the goal image and the final view.
#include "qnav/evaluation/episode_record.hpp"
#include "qnav/ground_truth.hpp"

namespace qnav {

ImageRGB draw_topdown_picture(const TopDownMap& map, const EpisodeRecord& record, const ObjectInstance* goal,
                              const Episode& episode, const ImageRGB& goal_image, const ImageRGB& final_view);

// An exploration run (`qnav explore`) on the same plan: the flown path, start and final pose,
// and in orange the scene's reachable free space the map never observed (`unseen`: centres of
// voxels `unseen_size` metres wide, at any height), under a header line `title`.
ImageRGB draw_exploration_picture(const TopDownMap& map, const std::vector<Eigen::Vector3d>& trajectory,
                                  const Eigen::Vector3d& start, const Pose& final_pose,
                                  const std::vector<Eigen::Vector3d>& unseen, double unseen_size,
                                  const std::string& title);

}  // namespace qnav

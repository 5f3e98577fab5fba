#pragma once
// The per-episode picture (paper, Fig. 2, right column): the floor plan and obstacles seen
// from above with the flown path, start (green), goal instance (red) and final pose (arrow),
// beside the goal image and the final view.
#include "qnav/evaluation/episode_record.hpp"
#include "qnav/ground_truth.hpp"

namespace qnav {

ImageRGB draw_topdown_picture(const TopDownMap& map, const EpisodeRecord& record, const ObjectInstance* goal,
                              const Episode& episode, const ImageRGB& goal_image, const ImageRGB& final_view);

}  // namespace qnav

#pragma once
// The per-episode picture: floor plan and obstacles seen from above, the flown path, start,
// goal instance and final pose (paper, Fig. 2, right column).
#include "qnav/evaluation/episode_record.hpp"
#include "qnav/ground_truth.hpp"

namespace qnav {

ImageRGB draw_topdown_picture(const TopDownMap& map, const EpisodeRecord& record, const ObjectInstance* goal,
                              const Episode& episode);

}  // namespace qnav

#pragma once
// The success test of the benchmark (paper, "Evaluation Metrics"), written once: the evaluator
// judges every finished episode with it, and the `oracle_success` stop criterion asks it whether
// stopping here would count, so the oracle can never disagree with the reported numbers.
#include <string>

#include "qnav/ground_truth.hpp"
#include "qnav/types/pose.hpp"

namespace qnav {

struct SuccessJudgement {
  bool success = false;
  double distance = -1.0;  // from the pose to the goal instance's box, metres
  int visible_pixels = 0;  // goal pixels in the camera image at the pose
  // Why: every unmet condition ("goal 1.62 m away (success within 1.50 m)", "goal not in view
  // (12 of 150 pixels)", "not stopped"), or what made it a success.
  std::string reason;
};

// Success: `stopped`, within `success_distance` of instance `goal_id`
// (GroundTruth::distance_to_instance) and at least GroundTruth::min_visible_pixels() of it
// visible from `pose`. Reads `truth` during the call only; throws qnav::Error for an unknown
// instance id.
SuccessJudgement judge_success(const GroundTruth& truth, int goal_id, const Pose& pose, bool stopped,
                               double success_distance);

}  // namespace qnav

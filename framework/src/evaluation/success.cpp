#include "qnav/evaluation/success.hpp"

#include <cstdio>

namespace qnav {

namespace {
std::string metres(double d) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f m", d);
  return text;
}
}  // namespace

SuccessJudgement judge_success(const GroundTruth& truth, int goal_id, const Pose& pose, bool stopped,
                               double success_distance) {
  SuccessJudgement j;
  j.distance = truth.distance_to_instance(goal_id, pose.position);
  j.visible_pixels = truth.visible_pixels(goal_id, pose);
  const int needed = truth.min_visible_pixels();
  const bool near = j.distance <= success_distance, in_view = j.visible_pixels >= needed;
  j.success = stopped && near && in_view;
  if (j.success) {
    j.reason = "stopped " + metres(j.distance) + " from the goal with " + std::to_string(j.visible_pixels) +
               " goal pixels in view";
    return j;
  }
  auto add = [&](const std::string& why) { j.reason += (j.reason.empty() ? "" : "; ") + why; };
  if (!near) add("goal " + metres(j.distance) + " away (success within " + metres(success_distance) + ")");
  if (!in_view)
    add("goal not in view (" + std::to_string(j.visible_pixels) + " of " + std::to_string(needed) + " pixels)");
  if (!stopped) add("not stopped");
  return j;
}

}  // namespace qnav

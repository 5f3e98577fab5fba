#pragma once
// Yaw along a trajectory (the paper's planner, "Flying to Image-Specified Objects: 3D Quadrotor
// Navigation via Cross-Graph Memory and Viewpoint Planning", Sec. V.B, turns the camera toward
// the viewpoint's yaw while flying, as FUEL does): from the current to the target yaw the short
// way round, within the yaw-rate limit, over the trajectory's duration, which is extended when
// the turn needs longer (the drone then hovers at the end while finishing the turn).
#include <vector>

namespace qnav {

// a wrapped into (-pi, pi].
double wrap_angle(double a);

struct YawProfile {
  double interval = 0.0;    // seconds between samples (<= the requested interval, so the samples end exactly at duration())
  std::vector<double> yaw;  // radians, each wrapped into (-pi, pi]; yaw[k] at time k * interval
  double duration() const { return yaw.empty() ? 0.0 : interval * static_cast<double>(yaw.size() - 1); }
  // Yaw at time t (clamped to [0, duration()]), interpolated the short way between samples.
  double at(double t) const;
};

// Samples from `current_yaw` to `target_yaw` (radians, any range) at constant yaw rate over
// max(duration, |turn| / max_yaw_rate) seconds, where the turn is the wrapped difference in
// (-pi, pi]. Throws qnav::Error for non-finite input, duration < 0, max_yaw_rate <= 0 or
// interval <= 0.
YawProfile plan_yaw(double current_yaw, double target_yaw, double duration, double max_yaw_rate, double interval);

}  // namespace qnav

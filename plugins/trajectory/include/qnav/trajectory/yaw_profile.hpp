#pragma once
// Yaw along a trajectory (the paper's planner, "Flying to Image-Specified Objects: 3D Quadrotor
// Navigation via Cross-Graph Memory and Viewpoint Planning", Sec. V.B, turns the camera toward
// the viewpoint's yaw while flying, as FUEL does): from the current to the target yaw the short
// way round, within the yaw-rate limit, over the trajectory's duration, which is extended when
// the turn needs longer (the drone then hovers at the end while finishing the turn).
#include <functional>
#include <vector>

#include <Eigen/Core>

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

// The camera looks along the flight (what FUEL's and most planners' "yaw along velocity" do for
// safety: the map ahead of the drone is then observed before it is flown through) and turns to
// `target_yaw` as late as the rate limit allows. Over [0, duration] every `interval` the yaw
// steps, within max_yaw_rate, towards the horizontal direction from position(t) to
// position(t + lookahead) while that is at least min_speed * lookahead long and the turn still
// left to target_yaw fits in the time remaining; otherwise towards target_yaw. Looking ahead
// (rather than along the velocity) turns the camera where the drone is about to go, also at a
// start from rest. Past `duration` it goes on turning (the drone hovers) until it reaches
// target_yaw. Throws qnav::Error for non-finite input, duration < 0, max_yaw_rate <= 0,
// interval <= 0, min_speed < 0 or lookahead <= 0.
YawProfile plan_yaw_along(double current_yaw, double target_yaw, double duration,
                          const std::function<Eigen::Vector3d(double t)>& position, double max_yaw_rate,
                          double interval, double min_speed, double lookahead = 1.0);

}  // namespace qnav

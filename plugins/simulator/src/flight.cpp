#include "qnav/sim/flight.hpp"

#include <algorithm>
#include <cmath>

namespace qnav::sim {

namespace {
double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }
Eigen::Vector3d clamp_norm(const Eigen::Vector3d& v, double max) {
  const double n = v.norm();
  return n > max ? Eigen::Vector3d(v * (max / n)) : v;
}
}  // namespace

TrajectorySample sample_at(const Trajectory& ref, double t) {
  const auto& s = ref.samples;
  if (s.empty()) return {};
  if (t <= s.front().t) return s.front();
  if (t >= s.back().t) {
    TrajectorySample end = s.back();
    end.velocity.setZero();
    end.acceleration.setZero();
    end.yaw_rate = 0;
    return end;
  }
  const auto it = std::upper_bound(s.begin(), s.end(), t, [](double x, const TrajectorySample& a) { return x < a.t; });
  const TrajectorySample& b = *it;
  const TrajectorySample& a = *(it - 1);
  const double f = (t - a.t) / std::max(1e-9, b.t - a.t);
  TrajectorySample out;
  out.t = t;
  out.position = a.position + f * (b.position - a.position);
  out.velocity = a.velocity + f * (b.velocity - a.velocity);
  out.acceleration = a.acceleration + f * (b.acceleration - a.acceleration);
  out.yaw = a.yaw + f * wrap(b.yaw - a.yaw);
  out.yaw_rate = a.yaw_rate + f * (b.yaw_rate - a.yaw_rate);
  return out;
}

FlightResult fly(const QuadrotorState& start, const Trajectory& ref, const FlightOptions& o,
                 const ClearanceQuery& clearance, const FrameHook& on_frame) {
  FlightResult r;
  QuadrotorState s = start;
  // Every frame goes through here; false: the hook takes control back after this frame.
  auto emit = [&](bool last) {
    r.frames.push_back(s);
    return !on_frame || on_frame(s, r.path_length, last) || last;
  };
  const double t0 = ref.samples.empty() ? 0.0 : ref.samples.front().t;
  const double t_end = ref.samples.empty() ? 0.0 : ref.samples.back().t;
  const double frame_dt = 1.0 / o.frame_rate;
  double next_frame = frame_dt, time = 0.0;
  // Conservative advancement: `safe` is how far the body may still move before the next query.
  const double cap = o.body_radius + 1.0;
  double safe = clearance(s.position, cap) - o.body_radius;
  if (!(safe > 0)) {  // also NaN
    r.collided = true;
    r.collision_point = s.position;
    r.final_state = s;
    emit(true);
    return r;
  }
  const Eigen::Vector3d goal = ref.samples.empty() ? s.position : ref.samples.back().position;
  // A committed execution ends after commit_time with the drone moving (the next plan continues
  // from its state); one that commits past the reference's end settles as a full one does.
  const bool committed = ref.commit_time > 0 && t0 + ref.commit_time < t_end + 1e-9;
  double next_telemetry = 0.0;
  auto record = [&](const TrajectorySample& ref_s) {
    if (time + 1e-9 < next_telemetry) return;
    next_telemetry += o.telemetry_period;
    r.telemetry.push_back({time, s.velocity.norm(), s.acceleration.norm(), ref_s.velocity.norm(), ref_s.acceleration.norm()});
  };
  while (time < o.max_duration) {  // exits through `end` below
    const TrajectorySample ref_s = sample_at(ref, t0 + time);
    // PD tracking with feed-forward acceleration, then the limits of the vehicle.
    Eigen::Vector3d a = ref_s.acceleration + o.kp * (ref_s.position - s.position) + o.kd * (ref_s.velocity - s.velocity);
    a = clamp_norm(a, 1.5 * o.a_max);
    Eigen::Vector3d v = clamp_norm(s.velocity + a * o.dt, 1.1 * o.v_max);
    const Eigen::Vector3d step = 0.5 * (s.velocity + v) * o.dt;
    const double yaw_err = wrap(ref_s.yaw - s.yaw);
    const double yaw_rate = std::clamp(ref_s.yaw_rate + 4.0 * yaw_err, -o.yaw_rate_max, o.yaw_rate_max);
    // Conservative advancement within the step: where the step is longer than the distance known
    // to be free, query again part way, so a step never jumps over a thin wall or a corner.
    const double moved = step.norm();
    double done = 0.0;
    bool hit = false;
    while (moved - done > safe) {
      done = std::min(moved, done + std::max(safe, 1e-4));
      safe = clearance(s.position + step * (done / moved), cap) - o.body_radius;
      if (!(safe > 0)) {  // also NaN
        hit = true;
        break;
      }
    }
    s.position = hit ? Eigen::Vector3d(s.position + step * (done / moved)) : Eigen::Vector3d(s.position + step);
    s.velocity = v;
    s.acceleration = a;
    s.yaw = wrap(s.yaw + yaw_rate * o.dt);
    s.yaw_rate = yaw_rate;
    time += o.dt;
    s.t = start.t + time;
    r.max_speed = std::max(r.max_speed, v.norm());
    r.max_acceleration = std::max(r.max_acceleration, a.norm());
    record(ref_s);
    if (hit) {
      r.path_length += done;
      r.collided = true;
      r.collision_point = s.position;
      emit(true);
      break;
    }
    r.path_length += moved;
    safe -= moved - done;
    if (safe <= 1e-4) {
      const double c = clearance(s.position, cap);
      safe = c - o.body_radius;
      if (!(safe > 0)) {  // also NaN
        r.collided = true;
        r.collision_point = s.position;
        emit(true);
        break;
      }
    }
    // Whether this step ends the flight is decided before its frame is handed on, so that the
    // hook knows the last frame (the one the next decision is made on) as it is made.
    const bool after_end = t0 + time >= t_end;
    const bool settled = (s.position - goal).norm() < 0.03 && s.velocity.norm() < 0.05 &&
                         std::abs(wrap(ref_s.yaw - s.yaw)) < 0.02;
    const bool end = (committed && time + 1e-9 >= ref.commit_time) ||
                     (after_end && (settled || t0 + time >= t_end + o.settle_time)) || !(time < o.max_duration);
    if (end) {
      emit(true);
      break;
    }
    if (time + 1e-9 >= next_frame) {
      next_frame += frame_dt;
      if (!emit(false)) {
        r.interrupted = true;
        break;
      }
    }
  }
  if (r.frames.empty()) emit(true);  // max_duration <= 0: the start is the only frame
  r.final_state = s;
  return r;
}

}  // namespace qnav::sim

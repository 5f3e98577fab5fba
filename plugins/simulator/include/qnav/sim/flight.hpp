#pragma once
// Quadrotor flight: a position + yaw reference tracked by a PD controller with feed-forward
// under velocity, acceleration and yaw-rate limits, with the body sphere checked against the
// scene continuously (conservative advancement: the body moves less than its current clearance
// between two distance queries, so it cannot tunnel through a thin wall).
#include <functional>
#include <vector>

#include "qnav/types/pose.hpp"
#include "qnav/types/trajectory.hpp"

namespace qnav::sim {

struct QuadrotorState {
  double t = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  double yaw = 0.0, yaw_rate = 0.0;
  Pose pose() const { return Pose::from_position_yaw(position, yaw); }
};

struct FlightOptions {
  double v_max = 2.0, a_max = 2.0, yaw_rate_max = M_PI / 2;
  double body_radius = 0.2;
  double frame_rate = 10.0;  // camera frames per second handed back
  double dt = 0.005;         // integration step, seconds
  double kp = 16.0, kd = 8.0;  // critically damped tracking (natural frequency 4 rad/s)
  double settle_time = 1.0;  // extra time after the reference ends to come to rest
  double max_duration = 120.0;
  double telemetry_period = 0.05;  // seconds between telemetry samples
};

struct FlightResult {
  std::vector<QuadrotorState> frames;  // at frame_rate; the last one is the final state
  double max_speed = 0.0, max_acceleration = 0.0;  // over every integration step
  std::vector<TelemetrySample> telemetry;          // every telemetry_period seconds (t from the start)
  bool collided = false;
  Eigen::Vector3d collision_point = Eigen::Vector3d::Zero();
  double path_length = 0.0;
  QuadrotorState final_state;
  bool interrupted = false;  // the frame handler took control back before the reference's end
};

// Distance from a point to the nearest surface, capped at `cap`.
using ClearanceQuery = std::function<double(const Eigen::Vector3d& p, double cap)>;

// Called for each frame as it is made, in time order, with the metres flown so far and whether
// it is the flight's last frame. Returning false (on a frame that is not the last) ends the
// flight there, the vehicle handing back its state at that frame, still moving: the state and
// records up to it are exactly those of the uninterrupted flight.
using FrameHook = std::function<bool(const QuadrotorState& state, double path_length, bool last)>;

// Flies `reference` from `start`: all of it and settling at its end, or, when the reference's
// commit_time is > 0, for commit_time seconds only, handing back a moving state.
FlightResult fly(const QuadrotorState& start, const Trajectory& reference, const FlightOptions& options,
                 const ClearanceQuery& clearance, const FrameHook& on_frame = {});

// The reference sample at time t (linear interpolation; holds the ends).
TrajectorySample sample_at(const Trajectory& reference, double t);

}  // namespace qnav::sim

#pragma once
#include <vector>

#include "qnav/plugin/plugin.hpp"
#include "qnav/types/observation.hpp"
#include "qnav/types/trajectory.hpp"

namespace qnav {

// What the environment reports after executing a trajectory.
struct ExecutionResult {
  std::vector<Observation> frames;  // camera frames along the flight, in time order
  bool collided = false;            // the body touched an obstacle; the episode ends
  double path_length = 0.0;         // metres actually flown
};

// The world the quadrotor flies in: a simulator scene, a user scan or a real drone.
class Environment : public Plugin {
 public:
  static constexpr const char* kStageName = "environment";
  ~Environment() override;
  // The current observation o_t with pose x_t.
  virtual Observation observe() = 0;
  // Flies a position + yaw reference through the tracking model.
  virtual ExecutionResult execute(const Trajectory& trajectory) = 0;
};

}  // namespace qnav

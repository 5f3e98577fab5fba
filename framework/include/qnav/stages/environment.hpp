#pragma once
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "qnav/plugin/plugin.hpp"
#include "qnav/types/episode.hpp"
#include "qnav/types/observation.hpp"
#include "qnav/types/trajectory.hpp"

namespace qnav {

class GroundTruth;

// What the environment reports after executing a trajectory.
struct ExecutionResult {
  std::vector<Observation> frames;  // camera frames along the flight at camera.rate_hz, in time order
  bool collided = false;            // the body touched an obstacle; the episode ends
  double path_length = 0.0;         // metres actually flown
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // at the end of the execution
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // at the end of the execution
  double yaw_rate = 0.0;                                   // at the end of the execution, rad/s
  double duration = 0.0;                                   // seconds flown
  // The vehicle's largest speed and acceleration during the execution (a real drone's state
  // estimator reports the same), and a decimated record of both for pictures.
  double max_speed = 0.0, max_acceleration = 0.0;
  std::vector<TelemetrySample> telemetry;  // t relative to the execution's start
  // The loop's frame handler took control back before the reference's end (a new obstacle on
  // the rest of it): the state above is the vehicle's at the last frame, possibly moving.
  bool interrupted = false;
};

// One camera frame handed to the navigation loop while a trajectory is being flown.
struct FlightFrame {
  const Observation* observation = nullptr;  // valid during the handler's call only
  int index = 0;             // 0, 1, ... within this execution
  double elapsed = 0.0;      // seconds since the execution started
  double path_length = 0.0;  // metres flown since the execution started
  bool last = false;         // the execution's planned final frame (the next decision's o_t); an
                             // interrupted execution ends on a frame handed on with last false
};
// Called for every frame in time order while it is made. Returning false on a frame that is not
// the last asks the vehicle to hand control back after it (FUEL's replanning when the map puts
// an obstacle on the rest of the trajectory); environments that cannot stop mid-flight fly on.
using FrameHandler = std::function<bool(const FlightFrame& frame)>;

// What `qnav dataset` asks an environment for.
struct DatasetRequest {
  std::string split;                   // "train" or "test"
  int episodes_per_difficulty = 10;    // balanced Easy / Medium / Hard
  std::filesystem::path output_dir;    // goal images go to output_dir / "goal_images"
  std::uint64_t seed = 0;
};

// The world the quadrotor flies in: a simulator scene, a user scan or a real drone.
class Environment : public Plugin {
 public:
  static constexpr const char* kStageName = "environment";
  ~Environment() override;
  // Places the quadrotor at the episode's start (loading its scene) and returns o_0.
  virtual Observation reset(const Episode& episode) = 0;
  // Flies a position + yaw reference through the tracking model, handing each frame to
  // `on_frame` (when set) as it is made; the result's frames are the same frames.
  virtual ExecutionResult execute(const Trajectory& trajectory, const FrameHandler& on_frame) = 0;
  ExecutionResult execute(const Trajectory& trajectory) { return execute(trajectory, FrameHandler{}); }
  // The goal image I_g of an episode from a dataset folder (PNG, RGB).
  virtual ImageRGB goal_image(const Episode& episode, const std::filesystem::path& dataset_dir);
  // The camera frame o = (rgb, depth, pose) at `pose` in the current episode's scene, without
  // flying there: trainers (the learned stop's pair sampling) label views anywhere. Call after
  // reset(); environments that cannot place the camera freely (a real drone) throw qnav::Error.
  virtual Observation observe_at(const Pose& pose);
  // Which frames of execute() need colour: the last one always, and every `every`-th (0: only
  // the last). The loop calls this after reset() with what its perception reads (the decision
  // frame and memory.frame_stride), so a simulator may leave out colour nobody looks at; depth
  // and poses are never affected. The default renders colour on every frame.
  virtual void set_rgb_stride(int /*every*/) {}
  // Ground truth of the current episode, or null (a real drone has none).
  virtual const GroundTruth* ground_truth() const { return nullptr; }
  // Generates a benchmark split; environments that cannot (a real drone) throw Error.
  virtual std::vector<Episode> generate_episodes(const DatasetRequest& request);
  // A short name for dataset folders, e.g. "apartment".
  virtual std::string dataset_name() const = 0;
};

}  // namespace qnav

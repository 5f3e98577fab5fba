#pragma once
// The navigation loop (DESIGN.md, "Data through one episode"). It sees only observations,
// poses and the goal image: never ground truth. Oracle plugins get ground truth through their
// own PluginContext, not through this loop.
#include <cstdint>
#include <string>
#include <vector>

#include "qnav/evaluation/episode_record.hpp"
#include "qnav/memory/memory_graph.hpp"
#include "qnav/pipeline.hpp"

namespace qnav {

// What was flown in an episode: the vehicle's own largest speed and acceleration, those of the
// references it was given (up to each reference's commit time), the time in the air, and the
// telemetry for the speed/acceleration-over-time picture. No ground truth: a real drone's
// state estimator gives the same.
struct FlightRecord {
  double flight_time = 0.0;  // seconds
  double max_speed = 0.0, max_acceleration = 0.0;
  double max_reference_speed = 0.0, max_reference_acceleration = 0.0;
  // Flights the planner cut short because the map put a new obstacle on the rest of them.
  int interruptions = 0;
  std::vector<TelemetrySample> telemetry;  // t since the episode's start
};

struct NavigationOutcome {
  Termination termination = Termination::step_limit;
  std::string reason;
  int steps = 0;
  int frames = 0;
  double path_length = 0.0;
  Observation final_observation;
  std::vector<Eigen::Vector3d> trajectory;
  // The memory graph at the end (zero without one) and how often the shortcut trigger fired.
  int object_nodes = 0;
  int observation_nodes = 0;
  int shortcut_triggers = 0;
  FlightRecord flight;
};

struct NavigatorOptions {
  int step_limit = 150;
  int max_planning_failures = 5;  // consecutive decisions without a trajectory
  int reselections = 5;           // nodes tried per decision when the planner finds no path
  double max_path_length = 0.0;   // metres; the episode ends once flown (0: no limit)
  double max_flight_time = 0.0;   // seconds; the episode ends once flown (0: no limit)
  bool require_stop_criterion = true;  // false: run without one (exploration runs)
};

// Sees what the loop does, for pictures and exploration curves. It gets the loop's own data
// (observations, the map, the nodes): never ground truth.
class NavigationObserver {
 public:
  virtual ~NavigationObserver();
  // One decision: the nodes the generators gave (before any was dropped for want of a path)
  // and the index of the one the planner flew to (-1: none).
  virtual void on_decision(int /*step*/, const Observation& /*observation*/, const OccupancyMap* /*map*/,
                           const std::vector<ActionNode>& /*nodes*/, int /*chosen*/) {}
  // The selected node's policy plan (SelectionPolicy::planned_tour), when it has one.
  virtual void on_tour(int /*step*/, const std::vector<Viewpoint>& /*tour*/) {}
  // After each frame was integrated; `path_length` flown so far.
  virtual void on_frame(const Observation& /*observation*/, const OccupancyMap* /*map*/, double /*path_length*/) {}
  // The memory graph after each decision's perception (only when the pipeline builds one).
  virtual void on_memory(int /*step*/, const MemoryGraph& /*memory*/) {}
};

// FNV-1a of the episode id mixed with the run's seed: the per-episode seed of stochastic
// stages (Detector::reset), independent of the order episodes run in. Tools that must see what
// an episode saw (the perception report's goal descriptions) use it too.
std::uint64_t episode_seed(std::uint64_t seed, const std::string& episode_id);

// Runs one episode with the pipeline's stages. Exceptions from plugins propagate (the
// evaluator records them and goes on).
NavigationOutcome navigate(Pipeline& pipeline, const Episode& episode, const ImageRGB& goal_image,
                           const NavigatorOptions& options, NavigationObserver* observer = nullptr);

}  // namespace qnav

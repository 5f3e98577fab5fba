#pragma once
// The simulated environment shared by the `apartment` and `scene_file` plugins: scenes from a
// SceneSource, the Embree camera, quadrotor flight with collisions, ground truth for the
// evaluator and oracles, and episode generation for `qnav dataset`.
#include <deque>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "qnav/config/params.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/sim/flight.hpp"
#include "qnav/sim/renderer.hpp"
#include "qnav/sim/scene.hpp"
#include "qnav/sim/true_map.hpp"
#include "qnav/stages/environment.hpp"

namespace qnav::sim {

// Where scenes come from.
class SceneSource {
 public:
  virtual ~SceneSource();
  virtual std::string name() const = 0;                                      // dataset name
  virtual std::vector<std::string> split(const std::string& split) const = 0;  // scene ids
  virtual std::shared_ptr<const Scene> load(const std::string& scene_id) = 0;
};

struct SimOptions {
  FlightOptions flight;
  CameraModel camera;
  double depth_noise_std = 0.0;
  RenderOptions render;
  TrueMapOptions true_map;
  double success_distance = 1.5;
  double vfov_deg = 90.0;
  int min_visible_pixels = 150;        // "the instance appears in the observation"
  // Goal images (habitat-like filter: the instance wholly in frame and unoccluded).
  double goal_min_visible_fraction = 0.9;
  double goal_min_coverage = 0.02;     // share of the image the instance covers
  double goal_min_distance = 0.8, goal_max_distance = 2.5;
  double goal_min_size = 0.25;         // largest box side of a goal instance, metres
  // Starts.
  double start_min_height = 0.5, start_max_height = 2.0;
  int scene_cache = 3;
  std::uint64_t seed = 0;
};

// The parameters every simulated environment declares, and SimOptions from them.
ParamList sim_parameters();
SimOptions sim_options(const Params& params, const Settings& settings);

// A scene with its renderer and (built on first use) its true-geometry map.
struct LoadedScene {
  std::shared_ptr<const Scene> scene;
  std::unique_ptr<Renderer> renderer;
  std::unique_ptr<TrueMap> map;
  const TrueMap& true_map(const TrueMapOptions& options);
};

class SimEnvironment;

class SimGroundTruth final : public GroundTruth {
 public:
  explicit SimGroundTruth(const SimEnvironment& env) : env_(env) {}
  const std::vector<ObjectInstance>& instances() const override;
  int goal_instance() const override;
  int visible_pixels(int id, const Pose& pose) const override;
  InstanceImage instance_image(const Pose& pose) const override;
  InstanceImage goal_instance_image() const override;
  DepthImage depth_image(const Pose& pose) const override;
  double clearance(const Eigen::Vector3d& p) const override;
  std::vector<Eigen::Vector3d> optimal_path(const Eigen::Vector3d& from) const override;
  double success_yaw(const Eigen::Vector3d& p) const override;
  TopDownMap top_down_map() const override;
  int min_visible_pixels() const override;
  std::vector<Eigen::Vector3d> explorable_space(const Eigen::Vector3d& from) const override;

 private:
  const SimEnvironment& env_;
};

class SimEnvironment : public Environment {
 public:
  SimEnvironment(std::unique_ptr<SceneSource> source, SimOptions options);
  ~SimEnvironment() override;

  Observation reset(const Episode& episode) override;
  using Environment::execute;
  // Renders each frame as the flight reaches it, so the handler's answer (stop here) takes
  // effect at once; the state handed back is then exactly the flight's at that frame.
  ExecutionResult execute(const Trajectory& trajectory, const FrameHandler& on_frame) override;
  const GroundTruth* ground_truth() const override { return &truth_; }
  Observation observe_at(const Pose& pose) override;
  std::vector<Episode> generate_episodes(const DatasetRequest& request) override;
  std::string dataset_name() const override { return source_->name(); }

  // For the ground truth, tests and benchmarks.
  LoadedScene& current() const;
  LoadedScene& load(const std::string& scene_id) const;
  const SimOptions& options() const { return options_; }
  const Episode& episode() const { return episode_; }
  const GoalRegion& goal_region() const;  // of the current episode (built on first use)
  // RGB + depth at `state`; depth only (an empty rgb) when `rgb` is false.
  Observation observe(const QuadrotorState& state, bool rgb = true);
  // Which frames of execute() get RGB: the last of each flight always, and of the others every
  // `every`-th (1, the default: all; 0: none). Colour is half of a frame's render time, and a
  // navigation loop that perceives only some frames (the frame of each decision, every
  // memory.frame_stride-th) can say so; the frames it does look at are rendered exactly as
  // before (qnav::Environment::set_rgb_stride; docs/evaluation_at_scale.md, "Where the time goes").
  void set_rgb_stride(int every) override { rgb_stride_ = every < 0 ? 0 : every; }

 private:
  friend class SimGroundTruth;
  std::unique_ptr<SceneSource> source_;
  SimOptions options_;
  SimGroundTruth truth_;
  mutable std::deque<std::pair<std::string, std::unique_ptr<LoadedScene>>> cache_;
  mutable LoadedScene* current_ = nullptr;
  Episode episode_;
  QuadrotorState state_;
  mutable std::unique_ptr<GoalRegion> goal_region_;
  std::vector<ObjectInstance> objects_;
  std::mt19937_64 noise_rng_;
  int rgb_stride_ = 1;
};

// A sub-mesh holding only the triangles of one instance (for unoccluded pixel counts).
std::shared_ptr<TriMesh> instance_mesh(const TriMesh& mesh, int instance);

}  // namespace qnav::sim

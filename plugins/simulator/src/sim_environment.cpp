#include "qnav/sim/sim_environment.hpp"

#include <cmath>
#include <functional>

#include "qnav/error.hpp"

namespace qnav::sim {

SceneSource::~SceneSource() = default;

ParamList sim_parameters() {
  return {
      param<int>("min_visible_pixels", 150, "goal pixels for 'the instance appears in the observation'").range(1, 1000000),
      param<double>("goal_min_visible_fraction", 0.9, "goal images: visible / unoccluded pixels of the instance")
          .range(0.05, 1.0),
      param<double>("goal_min_coverage", 0.02, "goal images: share of the image the instance covers").range(0.0, 1.0),
      param<double>("goal_min_distance", 0.8, "goal images: nearest camera distance to the instance centre, m")
          .range(0.2, 10),
      param<double>("goal_max_distance", 2.5, "goal images: farthest camera distance to the instance centre, m")
          .range(0.3, 20),
      param<double>("goal_min_size", 0.25, "goal instances: smallest allowed largest box side, m").range(0.0, 10),
      param<double>("start_min_height", 0.5, "start height above the floor, lower bound, m (paper: 0.5)").range(0.1, 5),
      param<double>("start_max_height", 2.0, "start height above the floor, upper bound, m (paper: 2)").range(0.1, 5),
      param<double>("clearance_margin", 0.1, "true-geometry planning keeps body_radius + this from surfaces, m")
          .range(0.0, 1.0),
      param<double>("tracking_gain", 16.0, "position gain kp of the tracking controller (kd = 2 sqrt(kp))")
          .range(0.5, 400),
      param<double>("ambient", 0.45, "ambient light of the renderer").range(0.0, 2.0),
      param<int>("render_threads", 2, "threads that render a frame").range(1, 64).outside_dataset_record(),
      param<std::string>("rays", "packets",
                         "ray kernel: packets (16 at a time, the same pixels as single), single, or coherent "
                         "(faster, 0.015% of depth pixels differ)")
          .one_of({"packets", "single", "coherent"})
          .outside_dataset_record(),
      param<int>("scene_cache", 3, "scenes kept loaded").range(1, 100).outside_dataset_record(),
  };
}

SimOptions sim_options(const Params& p, const Settings& s) {
  SimOptions o;
  o.camera = s.camera.model();
  o.depth_noise_std = s.camera.depth_noise_std;
  o.flight.v_max = s.agent.v_max;
  o.flight.a_max = s.agent.a_max;
  o.flight.yaw_rate_max = s.agent.yaw_rate_max_deg * M_PI / 180.0;
  o.flight.body_radius = s.agent.body_radius;
  o.flight.frame_rate = s.camera.rate_hz;
  o.flight.kp = p.get_double("tracking_gain");
  o.flight.kd = 2.0 * std::sqrt(o.flight.kp);
  o.render.ambient = static_cast<float>(p.get_double("ambient"));
  o.render.threads = p.get_int("render_threads");
  o.render.rays = ray_kernel_from_name(p.get<std::string>("rays"));
  o.true_map.resolution = s.map.resolution;
  o.true_map.clearance = s.agent.body_radius + p.get_double("clearance_margin");
  o.success_distance = s.task.success_distance;
  o.vfov_deg = s.camera.vfov_deg;
  o.min_visible_pixels = p.get_int("min_visible_pixels");
  o.goal_min_visible_fraction = p.get_double("goal_min_visible_fraction");
  o.goal_min_coverage = p.get_double("goal_min_coverage");
  o.goal_min_distance = p.get_double("goal_min_distance");
  o.goal_max_distance = p.get_double("goal_max_distance");
  o.goal_min_size = p.get_double("goal_min_size");
  o.start_min_height = p.get_double("start_min_height");
  o.start_max_height = p.get_double("start_max_height");
  o.scene_cache = p.get_int("scene_cache");
  o.seed = static_cast<std::uint64_t>(s.seed);
  if (o.goal_min_distance >= o.goal_max_distance)
    throw ConfigError(p.key_path() + ".goal_min_distance: " + std::to_string(o.goal_min_distance) +
                      " must be below goal_max_distance (" + std::to_string(o.goal_max_distance) + ")");
  if (o.start_min_height > o.start_max_height)
    throw ConfigError(p.key_path() + ".start_min_height: " + std::to_string(o.start_min_height) +
                      " exceeds start_max_height (" + std::to_string(o.start_max_height) + ")");
  return o;
}

const TrueMap& LoadedScene::true_map(const TrueMapOptions& options) {
  if (!map) map = std::make_unique<TrueMap>(*scene, *renderer, options);
  return *map;
}

std::shared_ptr<TriMesh> instance_mesh(const TriMesh& mesh, int instance) {
  auto out = std::make_shared<TriMesh>();
  out->materials = mesh.materials;
  std::vector<int> remap(mesh.positions.size(), -1);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (mesh.triangle_instance[t] != instance) continue;
    Eigen::Vector3i tri;
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.triangles[t][k];
      if (remap[v] < 0) {
        remap[v] = static_cast<int>(out->positions.size());
        out->positions.push_back(mesh.positions[v]);
        if (!mesh.uvs.empty()) out->uvs.push_back(mesh.uvs[v]);
      }
      tri[k] = remap[v];
    }
    out->triangles.push_back(tri);
    out->triangle_material.push_back(mesh.triangle_material[t]);
    out->triangle_instance.push_back(instance);
  }
  return out;
}

// ---- ground truth ----

const std::vector<ObjectInstance>& SimGroundTruth::instances() const { return env_.objects_; }
int SimGroundTruth::goal_instance() const { return env_.episode_.goal_object_id; }
int SimGroundTruth::min_visible_pixels() const { return env_.options_.min_visible_pixels; }

int SimGroundTruth::visible_pixels(int id, const Pose& pose) const {
  InstanceImage ids;
  env_.current().renderer->render(pose, env_.options_.camera, nullptr, nullptr, &ids);
  int n = 0;
  for (int v : ids.data) n += v == id;
  return n;
}

InstanceImage SimGroundTruth::instance_image(const Pose& pose) const {
  InstanceImage ids;
  env_.current().renderer->render(pose, env_.options_.camera, nullptr, nullptr, &ids);
  return ids;
}

DepthImage SimGroundTruth::depth_image(const Pose& pose) const {
  DepthImage depth;
  env_.current().renderer->render(pose, env_.options_.camera, nullptr, &depth, nullptr);
  return depth;
}

// The goal image was rendered with the same camera at the episode's goal camera pose.
InstanceImage SimGroundTruth::goal_instance_image() const { return instance_image(env_.episode_.goal_camera_pose); }

double SimGroundTruth::clearance(const Eigen::Vector3d& p) const {
  return env_.current().renderer->distance(p.cast<float>(), 10.0f);
}

std::vector<Eigen::Vector3d> SimGroundTruth::optimal_path(const Eigen::Vector3d& from) const {
  const GoalRegion& region = env_.goal_region();
  const TrueMap& map = env_.current().true_map(env_.options_.true_map);
  if (region.cells.empty()) return {};
  const GridShape& g = map.grid();
  Eigen::Vector3i start = g.cell_of(from);
  // Start from the nearest free voxel when the body sits between voxel centres near a wall.
  if (!map.free(start) || !std::isfinite(region.field[g.index(start)])) {
    double best = 1e9;
    const Eigen::Vector3i c0 = start;
    for (int dz = -2; dz <= 2; ++dz)
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const Eigen::Vector3i c = c0 + Eigen::Vector3i(dx, dy, dz);
          if (!g.contains(c) || !map.free(c) || !std::isfinite(region.field[g.index(c)])) continue;
          const double d = (g.center(c) - from).norm();
          if (d < best) {
            best = d;
            start = c;
          }
        }
    if (best > 1e8) return {};
  }
  const auto cells = descend(g, region.field, start);
  // Shortcuts must keep the full clearance on the continuous segment, not only at the voxel
  // centres the segment passes, or a corner is cut closer than the body allows.
  const Renderer& r = *env_.current().renderer;
  const float need = static_cast<float>(env_.options_.true_map.clearance);
  std::vector<Eigen::Vector3d> path = shortcut_path(
      g, cells, [&](const Eigen::Vector3d& p) { return r.distance(p.cast<float>(), need + 0.01f) >= need; }, 0.05);
  if (!path.empty() && (path.front() - from).norm() > 1e-6) path.insert(path.begin(), from);
  return path;
}

double SimGroundTruth::success_yaw(const Eigen::Vector3d& p) const {
  const ObjectInstance* goal = instance(goal_instance());
  if (!goal) return 0.0;
  const Eigen::Vector3d d = goal->box.center() - p;
  return std::atan2(d.y(), d.x());
}

std::vector<Eigen::Vector3d> SimGroundTruth::explorable_space(const Eigen::Vector3d& from) const {
  return env_.current().true_map(env_.options_.true_map).free_space_from(from);
}

TopDownMap SimGroundTruth::top_down_map() const {
  return env_.current().true_map(env_.options_.true_map).top_down();
}

// ---- environment ----

SimEnvironment::SimEnvironment(std::unique_ptr<SceneSource> source, SimOptions options)
    : source_(std::move(source)), options_(std::move(options)), truth_(*this) {}

SimEnvironment::~SimEnvironment() = default;

LoadedScene& SimEnvironment::load(const std::string& scene_id) const {
  for (auto& [id, s] : cache_)
    if (id == scene_id) return *s;
  auto loaded = std::make_unique<LoadedScene>();
  std::shared_ptr<const Scene> scene = const_cast<SceneSource&>(*source_).load(scene_id);
  loaded->scene = scene;
  auto mesh = std::shared_ptr<const TriMesh>(scene, &scene->mesh);
  loaded->renderer = std::make_unique<Renderer>(mesh, scene->lights, options_.render);
  cache_.emplace_back(scene_id, std::move(loaded));
  while (static_cast<int>(cache_.size()) > options_.scene_cache) {
    if (cache_.front().second.get() == current_) current_ = nullptr;
    cache_.pop_front();
  }
  return *cache_.back().second;
}

LoadedScene& SimEnvironment::current() const {
  if (!current_) throw Error("environment: no episode has been reset yet");
  return *current_;
}

const GoalRegion& SimEnvironment::goal_region() const {
  if (!goal_region_) {
    LoadedScene& s = current();
    const ObjectInstance* goal = truth_.instance(episode_.goal_object_id);
    if (!goal) throw Error("episode " + episode_.episode_id + ": no instance " + std::to_string(episode_.goal_object_id));
    goal_region_ = std::make_unique<GoalRegion>(make_goal_region(s.true_map(options_.true_map), *s.renderer, *goal,
                                                                 options_.success_distance, options_.vfov_deg));
  }
  return *goal_region_;
}

Observation SimEnvironment::observe(const QuadrotorState& state, bool rgb) {
  Observation o;
  o.pose = state.pose();
  o.time = state.t;
  current().renderer->render(o.pose, options_.camera, rgb ? &o.rgb : nullptr, &o.depth, nullptr);
  if (options_.depth_noise_std > 0) {
    std::normal_distribution<float> noise(0.0f, static_cast<float>(options_.depth_noise_std));
    for (float& d : o.depth.data)
      if (std::isfinite(d) && d > 0.0f) d = std::max(0.0f, d + noise(noise_rng_));
  }
  return o;
}

Observation SimEnvironment::observe_at(const Pose& pose) {
  QuadrotorState at;
  at.position = pose.position;
  at.yaw = pose.yaw();
  at.t = state_.t;
  return observe(at);
}

Observation SimEnvironment::reset(const Episode& episode) {
  current_ = &load(episode.scene_id);
  episode_ = episode;
  goal_region_.reset();
  objects_ = current_->scene->objects();
  if (!truth_.instance(episode.goal_object_id))
    throw Error("episode " + episode.episode_id + ": scene " + episode.scene_id + " has no instance " +
                std::to_string(episode.goal_object_id));
  // Depth noise is seeded per episode: the same config and seed give the same episode.
  noise_rng_.seed(options_.seed ^ std::hash<std::string>{}(episode.episode_id));
  state_ = QuadrotorState();
  state_.position = episode.start.position;
  state_.yaw = episode.start.yaw();
  return observe(state_);
}

ExecutionResult SimEnvironment::execute(const Trajectory& trajectory, const FrameHandler& on_frame) {
  for (size_t i = 0; i < trajectory.samples.size(); ++i) {
    const TrajectorySample& s = trajectory.samples[i];
    if (!s.position.allFinite() || !s.velocity.allFinite() || !s.acceleration.allFinite() || !std::isfinite(s.yaw) ||
        !std::isfinite(s.t) || (i > 0 && s.t < trajectory.samples[i - 1].t))
      throw Error("environment: trajectory sample " + std::to_string(i) + " is not finite or goes back in time");
  }
  if (!std::isfinite(trajectory.commit_time) || trajectory.commit_time < 0)
    throw Error("environment: trajectory commit_time " + std::to_string(trajectory.commit_time) +
                " is not a finite number of seconds >= 0");
  ExecutionResult r;
  const Renderer& renderer = *current().renderer;
  auto hook = [&](const QuadrotorState& state, double path_length, bool last) {
    const size_t i = r.frames.size();
    const bool rgb = last || (rgb_stride_ > 0 && (i + 1) % static_cast<size_t>(rgb_stride_) == 0);
    r.frames.push_back(observe(state, rgb));
    if (!on_frame) return true;
    FlightFrame f;
    f.observation = &r.frames.back();
    f.index = static_cast<int>(i);
    f.elapsed = state.t - state_.t;
    f.path_length = path_length;
    f.last = last;
    return on_frame(f);
  };
  const FlightResult f = fly(
      state_, trajectory, options_.flight,
      [&](const Eigen::Vector3d& p, double cap) {
        return static_cast<double>(renderer.distance(p.cast<float>(), static_cast<float>(cap)));
      },
      hook);
  // Interrupted on a depth-only frame: it becomes the decision frame, which is read in colour.
  // Colour only (no depth), so the depth noise drawn for it stays the one the map integrated.
  if (f.interrupted && !r.frames.empty() && r.frames.back().rgb.data.empty())
    renderer.render(r.frames.back().pose, options_.camera, &r.frames.back().rgb, nullptr, nullptr);
  r.interrupted = f.interrupted;
  r.collided = f.collided;
  r.path_length = f.path_length;
  r.duration = f.final_state.t - state_.t;
  state_ = f.final_state;
  r.velocity = state_.velocity;
  r.acceleration = state_.acceleration;
  r.yaw_rate = state_.yaw_rate;
  r.max_speed = f.max_speed;
  r.max_acceleration = f.max_acceleration;
  r.telemetry = f.telemetry;
  return r;
}

}  // namespace qnav::sim

// Simulator benchmarks: scene build, a 256x256 RGB + depth + instance render, one simulated
// frame as an episode pays it (render + map integration), collision queries (nearest-surface
// distance, a checked flight), and episode generation.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "qnav/config/config.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/planning/time_parametrization.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/sim/apartment_generator.hpp"
#include "qnav/sim/flight.hpp"
#include "qnav/sim/renderer.hpp"
#include "qnav/sim/sim_environment.hpp"
#include "qnav/stages/occupancy_map.hpp"
#include "bench_scene.hpp"

using namespace qnav;
using namespace qnav::sim;
using qnav::bench::catalog;
using qnav::bench::renderer;
using qnav::bench::scene;

namespace {

// Camera poses in the middle of each room, turning, at 1.2 m.
std::vector<Pose> poses() {
  std::vector<Pose> out;
  for (const auto& room : scene().rooms)
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d c = room.footprint.center();
      out.push_back(Pose::from_position_yaw(Eigen::Vector3d(c.x(), c.y(), 1.2), k * M_PI / 2));
    }
  return out;
}

void scene_build(benchmark::State& state) {
  std::uint64_t seed = 900000;
  for (auto _ : state) {
    Scene s = build_apartment("b", seed++, ApartmentOptions{}, catalog(), default_textures_jar());
    benchmark::DoNotOptimize(s.mesh.triangles.data());
    state.counters["triangles"] = static_cast<double>(s.mesh.triangles.size());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(scene_build)->Name("scene_build/apartment")->Unit(benchmark::kMillisecond)->Iterations(5);

void bvh_build(benchmark::State& state) {
  auto mesh = std::make_shared<TriMesh>(scene().mesh);
  for (auto _ : state) {
    Renderer r(mesh, scene().lights, RenderOptions{});
    benchmark::DoNotOptimize(&r);
  }
  state.counters["triangles"] = static_cast<double>(mesh->triangles.size());
}
BENCHMARK(bvh_build)->Name("scene_build/embree_bvh")->Unit(benchmark::kMillisecond)->Iterations(5);

// Args: render threads, and the ray kernel (0 single, 1 packets, 2 coherent).
RayKernel kernel_arg(std::int64_t k) { return k == 0 ? RayKernel::single : k == 1 ? RayKernel::packets : RayKernel::coherent; }

void render(benchmark::State& state) {
  RenderOptions opt;
  opt.threads = static_cast<int>(state.range(0));
  opt.rays = kernel_arg(state.range(1));
  const Renderer r(std::make_shared<TriMesh>(scene().mesh), scene().lights, opt);
  const CameraModel cam = CameraModel::from_fov(256, 256, 90, 90);
  const auto ps = poses();
  ImageRGB rgb;
  DepthImage depth;
  InstanceImage ids;
  size_t i = 0;
  for (auto _ : state) {
    r.render(ps[i++ % ps.size()], cam, &rgb, &depth, &ids);
    benchmark::DoNotOptimize(rgb.data.data());
  }
  state.SetItemsProcessed(state.iterations());  // frames per second
  state.counters["triangles"] = static_cast<double>(scene().mesh.triangles.size());
}
BENCHMARK(render)
    ->Name("render/rgb_depth_instance_256")
    ->ArgNames({"threads", "rays"})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Args({2, 1})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The benchmark scene as a one-scene source, so frames go through SimEnvironment::observe as
// in an episode (the Observation allocated and filled as the navigation loop receives it).
class BenchSceneSource final : public SceneSource {
 public:
  std::string name() const override { return "bench"; }
  std::vector<std::string> split(const std::string&) const override { return {"bench"}; }
  std::shared_ptr<const Scene> load(const std::string&) override { return std::make_shared<Scene>(scene()); }
};

// One simulated frame of configs/default.yaml: SimEnvironment::observe (RGB + depth at the
// next pose of the recorded flight) and the octomap plugin's integrate of that depth (0.1 m,
// max_range 4.5 m, every pixel), the two things the navigation loop does per frame. The map
// has seen the whole flight once before the timing starts and keeps growing, as a map does
// in the middle of an episode (about 1100 frames in one map). Args: render threads, and
// rgb = 0 for a depth-only render (what a frame costs when nobody looks at its colours), and the
// ray kernel (0 single, 1 packets: the default, 2 coherent).
void frame(benchmark::State& state) {
  const auto& flight = qnav::bench::recorded_flight();
  SimOptions o;
  o.camera = qnav::bench::camera();
  o.render.threads = static_cast<int>(state.range(0));
  o.render.rays = kernel_arg(state.range(2));
  const bool rgb = state.range(1) != 0;
  SimEnvironment env(std::make_unique<BenchSceneSource>(), o);
  Episode ep;
  ep.episode_id = "bench";
  ep.scene_id = "bench";
  ep.start = flight.front().pose;
  ep.goal_object_id = scene().objects().front().id;
  env.reset(ep);
  StageConfig sc = StageConfig::of_type("octomap");
  sc.key_path = "pipeline.occupancy_map";
  auto map = qnav::bench::plugin_registry().create<OccupancyMap>(sc, qnav::bench::default_settings());
  const CameraModel cam = qnav::bench::camera();
  for (const auto& f : flight) map->integrate(f.depth, f.pose, cam);
  size_t i = 0;
  for (auto _ : state) {
    const Pose& pose = flight[i++ % flight.size()].pose;
    if (rgb) {
      const Observation obs = env.observe_at(pose);
      map->integrate(obs.depth, obs.pose, cam);
      benchmark::DoNotOptimize(obs.rgb.data.data());
    } else {
      DepthImage depth;
      env.current().renderer->render(pose, cam, nullptr, &depth, nullptr);
      map->integrate(depth, pose, cam);
    }
  }
  state.SetItemsProcessed(state.iterations());  // frames per second
}
BENCHMARK(frame)
    ->Name("frame/render_integrate_octomap")
    ->ArgNames({"threads", "rgb", "rays"})
    ->Args({1, 1, 0})
    ->Args({1, 1, 1})
    ->Args({2, 1, 1})
    ->Args({1, 0, 0})
    ->Args({1, 0, 1})
    ->Args({1, 0, 2})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void distance_query(benchmark::State& state) {
  const Eigen::AlignedBox3d b = scene().bounds();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 4096; ++i)
    pts.push_back((b.min() + Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(b.sizes())).cast<float>());
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(renderer().distance(pts[i++ % pts.size()], 1.2f));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(distance_query)->Name("collision/distance_query");

void checked_flight(benchmark::State& state) {
  // A collision-free 3 m straight flight (the first found across a room centre), checked all
  // the way: the cost of continuous collision checking per flight.
  std::vector<Eigen::Vector3d> segment;
  for (const auto& room : scene().rooms) {
    const Eigen::Vector2d c = room.footprint.center();
    for (double z = 1.0; z <= 2.0 && segment.empty(); z += 0.25)
      for (int axis = 0; axis < 2 && segment.empty(); ++axis) {
        Eigen::Vector3d a(c.x(), c.y(), z), b = a;
        a[axis] -= 1.5;
        b[axis] += 1.5;
        bool clear = true;
        for (double f = 0; f <= 1.0 && clear; f += 0.01)
          clear = renderer().distance((a + f * (b - a)).cast<float>(), 0.5f) > 0.4f;
        if (clear) segment = {a, b};
      }
    if (!segment.empty()) break;
  }
  if (segment.empty()) {
    state.SkipWithError("no free 3 m segment in the benchmark scene");
    return;
  }
  TimeParametrizationOptions o;
  const Trajectory ref = time_parametrize(segment, 0, 0, o);
  QuadrotorState s;
  s.position = ref.samples.front().position;
  FlightOptions fo;
  double queries = 0;
  for (auto _ : state) {
    const FlightResult r = fly(s, ref, fo, [&](const Eigen::Vector3d& p, double cap) {
      ++queries;
      return static_cast<double>(renderer().distance(p.cast<float>(), static_cast<float>(cap)));
    });
    benchmark::DoNotOptimize(r.path_length);
    if (r.collided) {
      state.SkipWithError("the benchmark flight collided");
      return;
    }
  }
  state.counters["distance_queries_per_flight"] = queries / static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(checked_flight)->Name("collision/checked_flight_3m")->Unit(benchmark::kMillisecond);

void episode_generation(benchmark::State& state) {
  PluginRegistry registry({QNAV_BUILD_PLUGIN_DIR});
  const Config config = Config::parse("defaults: ['" + std::string(QNAV_SOURCE_DIR) +
                                          "/configs/benchmark.yaml']\npipeline:\n  environment: {test_scenes: 1, scene_dir: ''}\n",
                                      "bench.yaml");
  const Settings settings = Settings::from_config(config);
  auto env = registry.create<Environment>(config.stage("pipeline.environment"), settings);
  const auto dir = std::filesystem::temp_directory_path() / "qnav_bench_episodes";
  size_t episodes = 0;
  for (auto _ : state) {
    DatasetRequest req;
    req.split = "test";
    req.episodes_per_difficulty = 2;
    req.output_dir = dir;
    episodes += env->generate_episodes(req).size();
  }
  std::filesystem::remove_all(dir);
  state.SetItemsProcessed(static_cast<std::int64_t>(episodes));  // episodes per second
}
BENCHMARK(episode_generation)->Name("episodes/generate_6_one_scene")->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace


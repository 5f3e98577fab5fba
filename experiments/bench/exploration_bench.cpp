// Mapping and exploration benchmarks on the recorded flight (bench_scene.hpp), named so they
// compare directly:
//   map_integrate/stock_octomap   OctoMap's own insertPointCloud on the frames (the baseline)
//   map_integrate/octomap         the octomap plugin (one ray per distinct endpoint voxel)
//   map_integrate/voxel_grid      the voxel_grid plugin
//   frontier_update               incremental frontier voxels + PCL clusters after each frame
//   viewpoint_generation          one frontier_viewpoints decision (frontiers + viewpoints + scoring)
//   safe_astar/field              the Dijkstra field that gives D for every candidate
//   safe_astar/pair               one bounded A* (an action-node -> observation-node edge)
//   tour_update/warm:0|1/latency:0|1
//                                 one fuel_tour decision over 30 clusters x 3 viewpoints: cold
//                                 (every length computed) or warm (one cluster new, as between
//                                 decisions); the tour's objective time (0) or latency (1)
//   tour_atsp/clusters:N          the open ATSP alone on N clusters
//   tour_latency/clusters:N       the open minimum-latency tour alone on N clusters
// Per-decision timings also report the median ("median_ms"), the goal's statistic.
#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "bench_scene.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/exploration/atsp.hpp"
#include "qnav/exploration/exploration_tour.hpp"
#include "qnav/exploration/frontier_viewpoints.hpp"
#include "qnav/mapping/depth_endpoints.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/occupancy_map.hpp"

using namespace qnav;
using namespace qnav::bench;

namespace {

std::unique_ptr<OccupancyMap> make_map(const std::string& type) {
  StageConfig sc = StageConfig::of_type(type);
  sc.key_path = "pipeline.occupancy_map";
  return plugin_registry().create<OccupancyMap>(sc, Settings{});
}

// Each iteration integrates the next recorded frame; the map starts over after each pass.
void stock_octomap(benchmark::State& state) {
  const auto& frames = recorded_flight();
  octomap::OcTree tree(0.1);
  tree.setProbHit(0.65);
  tree.setProbMiss(0.35);
  tree.setClampingThresMin(0.12);
  tree.setClampingThresMax(0.97);
  DepthEndpoints rays;
  size_t i = 0;
  for (auto _ : state) {
    if (i % frames.size() == 0) {
      state.PauseTiming();
      tree.clear();
      state.ResumeTiming();
    }
    const Frame& f = frames[i++ % frames.size()];
    // The same depth cleaning; readings without a return go beyond max_range, which
    // insertPointCloud truncates and clears, as the plugins do.
    depth_endpoints(f.depth, f.pose, camera(), 4.5, 1, rays);
    octomap::Pointcloud cloud;
    for (const auto& p : rays.hits) cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    for (const auto& p : rays.clears) {
      const Eigen::Vector3d q = rays.origin + (p - rays.origin) * 1.1;
      cloud.push_back(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()));
    }
    const Eigen::Vector3d o = f.pose.position;
    tree.insertPointCloud(cloud, octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()), static_cast<float>(o.z())), 4.5);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(stock_octomap)->Name("map_integrate/stock_octomap")->Unit(benchmark::kMillisecond);

void plugin_map(benchmark::State& state, const std::string& type) {
  const auto& frames = recorded_flight();
  auto map = make_map(type);
  const CameraModel cam = camera();
  size_t i = 0;
  for (auto _ : state) {
    if (i % frames.size() == 0) {
      state.PauseTiming();
      map->reset();
      state.ResumeTiming();
    }
    const Frame& f = frames[i++ % frames.size()];
    map->integrate(f.depth, f.pose, cam);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_CAPTURE(plugin_map, octomap, std::string("octomap"))->Name("map_integrate/octomap")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(plugin_map, voxel_grid, std::string("voxel_grid"))
    ->Name("map_integrate/voxel_grid")
    ->Unit(benchmark::kMillisecond);

exploration::FrontierViewpointOptions viewpoint_options() {
  const Settings s;
  exploration::FrontierViewpointOptions o;
  o.path.radius = s.agent.body_radius + 0.1;
  o.path.min_z = 0.4;
  o.path.max_z = 2.2;
  o.frustum.range = s.map.max_range;
  return o;
}

// Times `work` once per recorded frame (after integrating it, untimed) over whole passes.
template <class Work>
void per_frame(benchmark::State& state, const std::string& map_type, Work&& work) {
  const auto& frames = recorded_flight();
  auto map = make_map(map_type);
  std::vector<double> ms;
  size_t i = 0;
  for (auto _ : state) {
    state.PauseTiming();
    if (i % frames.size() == 0) {
      map->reset();
      work(nullptr, frames[0].pose);  // starts over
    }
    const Frame& f = frames[i++ % frames.size()];
    map->integrate(f.depth, f.pose, camera());
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    work(map.get(), f.pose);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  state.counters["median_ms"] = median(ms);
  state.SetItemsProcessed(state.iterations());
}

void frontier_update(benchmark::State& state) {
  const auto o = viewpoint_options();
  exploration::FrontierTracker tracker(o.path.min_z - 1.0, o.path.max_z + 1.0, o.clustering);
  size_t clusters = 0;
  per_frame(state, "voxel_grid", [&](const OccupancyMap* map, const Pose&) {
    if (!map) return tracker.reset();
    tracker.update(*map);
    clusters = tracker.clusters().size();
  });
  state.counters["clusters"] = static_cast<double>(clusters);
}
BENCHMARK(frontier_update)->Name("frontier_update")->Iterations(48)->Unit(benchmark::kMillisecond);

void viewpoint_generation(benchmark::State& state) {
  exploration::FrontierViewpoints gen(viewpoint_options());
  size_t nodes = 0, candidates = 0;
  per_frame(state, state.range(0) ? "octomap" : "voxel_grid", [&](const OccupancyMap* map, const Pose& pose) {
    if (!map) return gen.reset();
    nodes = gen.generate(*map, pose).size();
    candidates = gen.candidate_count();
  });
  state.counters["nodes"] = static_cast<double>(nodes);
  state.counters["candidates"] = static_cast<double>(candidates);
}
BENCHMARK(viewpoint_generation)->Name("viewpoint_generation")->ArgName("octomap")->Arg(0)->Arg(1)->Iterations(48)->Unit(benchmark::kMillisecond);

// The whole flight integrated; then the field from the last pose to every candidate of the
// last decision, and the A* from the last pose to the farthest reachable candidate.
void safe_astar(benchmark::State& state) {
  const auto& frames = recorded_flight();
  auto map = make_map("voxel_grid");
  exploration::FrontierViewpoints gen(viewpoint_options());
  for (const auto& f : frames) map->integrate(f.depth, f.pose, camera());
  const auto nodes = gen.generate(*map, frames.back().pose);
  std::vector<Eigen::Vector3d> targets;
  for (const auto& n : nodes) targets.push_back(n.viewpoint.position);
  exploration::SafePathField field(viewpoint_options().path);
  const Eigen::Vector3d a = frames.back().pose.position;
  field.update(*map, a, targets);  // classification cached, as across decisions
  // The pair: from the pose to the farthest reachable candidate.
  Eigen::Vector3d b = a;
  for (const auto& t : targets)
    if (std::isfinite(field.distance(t)) && field.distance(t) > field.distance(b)) b = t;
  double length = 0;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      field.update(*map, a, targets);
      length = static_cast<double>(field.settled_cells());
    } else {
      length = field.astar_length(*map, a, b, 200000);
    }
    benchmark::DoNotOptimize(length);
  }
  state.counters[state.range(0) == 0 ? "settled_cells" : "length_m"] = length;
  state.counters["targets"] = static_cast<double>(targets.size());
}
BENCHMARK(safe_astar)->Name("safe_astar")->ArgName("pair")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

namespace {

// 30 clusters of 3 viewpoints at clear lattice cells of the recorded flight's map (seeded).
struct TourScene {
  std::unique_ptr<OccupancyMap> map;
  Pose pose;
  std::vector<ActionNode> nodes;
  std::vector<Eigen::Vector3d> spare;  // clear cells for the clusters that appear later
};

const TourScene& tour_scene() {
  static const TourScene scene = [] {
    TourScene t;
    t.map = make_map("voxel_grid");
    const auto& frames = recorded_flight();
    for (const auto& f : frames) t.map->integrate(f.depth, f.pose, camera());
    t.pose = frames.back().pose;
    exploration::SafePathField field(viewpoint_options().path);
    field.sync(*t.map, t.pose.position);
    std::vector<Eigen::Vector3d> clear;
    const Eigen::AlignedBox3d known = t.map->known_bounds();
    for (double x = known.min().x(); x < known.max().x(); x += 0.2)
      for (double y = known.min().y(); y < known.max().y(); y += 0.2)
        for (double z : {0.8, 1.2, 1.6}) {
          const Eigen::Vector3d p = field.snap({x, y, z});
          if (field.cell_class_at(*t.map, p) == exploration::CellClass::clear) clear.push_back(p);
        }
    std::mt19937_64 rng(5);
    std::shuffle(clear.begin(), clear.end(), rng);
    std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
    for (int c = 0; c < 30; ++c)
      for (int k = 0; k < 3; ++k) {
        ActionNode n;
        n.cluster = c;
        n.viewpoint.position = clear[3 * c + k];
        n.viewpoint.yaw = yaw(rng);
        n.information = 10.0 + k;
        t.nodes.push_back(n);
      }
    t.spare.assign(clear.begin() + 90, clear.begin() + std::min<size_t>(clear.size(), 190));
    return t;
  }();
  return scene;
}

exploration::ExplorationTourOptions tour_options() {
  exploration::ExplorationTourOptions o;
  o.path = viewpoint_options().path;
  o.path.unknown_blocked = false;
  o.path.unknown_cost = 1.0;
  return o;
}

void tour_update(benchmark::State& state) {
  const TourScene& t = tour_scene();
  const bool warm = state.range(0) != 0;
  exploration::ExplorationTourOptions o = tour_options();
  if (state.range(1) != 0) o.objective = exploration::TourObjective::latency;
  exploration::ExplorationTour tour(o);
  std::vector<ActionNode> nodes = t.nodes;
  tour.plan(*t.map, t.pose, Eigen::Vector3d::Zero(), nodes);
  std::vector<double> ms;
  int next = 0, clusters = 0;
  for (auto _ : state) {
    if (warm) {
      // One cluster replaced by a new one (a new id and place), as after a flight.
      const int c = next % 30;
      for (int k = 0; k < 3; ++k) {
        nodes[3 * c + k].cluster = 100 + next;
        nodes[3 * c + k].viewpoint.position = t.spare[(3 * next + k) % t.spare.size()];
      }
      ++next;
    } else {
      tour.reset();
    }
    const auto t0 = std::chrono::steady_clock::now();
    const exploration::TourPlan plan = tour.plan(*t.map, t.pose, Eigen::Vector3d::Zero(), nodes);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    clusters = plan.clusters;
    benchmark::DoNotOptimize(plan.chosen);
  }
  state.counters["median_ms"] = median(ms);
  state.counters["max_ms"] = *std::max_element(ms.begin(), ms.end());  // the worst decision: a new cluster far from the rest
  state.counters["clusters"] = clusters;
}
BENCHMARK(tour_update)
    ->Name("tour_update")
    ->ArgNames({"warm", "latency"})
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->Iterations(30)
    ->Unit(benchmark::kMillisecond);

void tour_atsp(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 12.0);
  std::vector<Eigen::Vector3d> p(n + 1);
  for (auto& q : p) q = {u(rng), u(rng), 1.0};
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n + 1, n + 1);
  for (int i = 0; i <= n; ++i)
    for (int j = 1; j <= n; ++j)
      if (i != j) c(i, j) = (p[i] - p[j]).norm() / 2.0 + 0.3 * ((i * 7 + j * 3) % 5);
  double cost = 0;
  for (auto _ : state) {
    cost = exploration::solve_open_atsp(c).cost;
    benchmark::DoNotOptimize(cost);
  }
  state.counters["tour_s"] = cost;
}
BENCHMARK(tour_atsp)->Name("tour_atsp")->ArgName("clusters")->Arg(10)->Arg(30)->Arg(60)->Unit(benchmark::kMillisecond);

void tour_latency(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 12.0), gain(5.0, 200.0);
  std::vector<Eigen::Vector3d> p(n + 1);
  for (auto& q : p) q = {u(rng), u(rng), 1.0};
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n + 1, n + 1);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(n + 1);
  for (int i = 0; i <= n; ++i) {
    if (i > 0) w[i] = gain(rng);
    for (int j = 1; j <= n; ++j)
      if (i != j) c(i, j) = (p[i] - p[j]).norm() / 2.0 + 0.3 * ((i * 7 + j * 3) % 5);
  }
  double latency = 0;
  for (auto _ : state) {
    latency = exploration::solve_open_latency_tour(c, w).cost;
    benchmark::DoNotOptimize(latency);
  }
  state.counters["latency"] = latency;
}
BENCHMARK(tour_latency)->Name("tour_latency")->ArgName("clusters")->Arg(10)->Arg(30)->Arg(60)->Unit(benchmark::kMillisecond);

}  // namespace

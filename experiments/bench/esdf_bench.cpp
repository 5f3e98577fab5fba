// The ESDF of the trajectory optimisation ("Flying to Image-Specified Objects: 3D Quadrotor
// Navigation via Cross-Graph Memory and Viewpoint Planning", Sec. V.B, after FUEL), on the
// octomap of the whole recorded flight (as safe_astar builds its map):
//   planning/esdf        Esdf::compute over an 8 x 8 x 3 m window (0.1 m: 80 x 80 x 30 voxels)
//                        centred on the flight's last pose, the object reused as the planner does
//   planning/esdf_query  1000 distance + gradient queries at random points of that window (the
//                        optimiser's collision term asks this many per cost evaluation or so)
// Both report median_ms, per compute and per 1000 queries.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench_scene.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/occupancy_map.hpp"
#include "qnav/trajectory/esdf.hpp"

using namespace qnav;
using namespace qnav::bench;

namespace {

// The octomap after the whole flight, built once for both benchmarks.
const OccupancyMap& flight_map() {
  static const std::unique_ptr<OccupancyMap> map = [] {
    StageConfig sc = StageConfig::of_type("octomap");
    sc.key_path = "pipeline.occupancy_map";
    auto m = plugin_registry().create<OccupancyMap>(sc, default_settings());
    for (const auto& f : recorded_flight()) m->integrate(f.depth, f.pose, camera());
    return m;
  }();
  return *map;
}

Eigen::AlignedBox3d planning_window() {
  const Eigen::Vector3d c = recorded_flight().back().pose.position;
  const Eigen::Vector3d half(4.0, 4.0, 1.5);
  return Eigen::AlignedBox3d(c - half, c + half);
}

// The recorded flight's map, or null with the benchmark marked as skipped (and why).
const OccupancyMap* flight_map_or_skip(benchmark::State& state) {
  try {
    return &flight_map();
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return nullptr;
  }
}

void esdf_compute(benchmark::State& state) {
  const OccupancyMap* map = flight_map_or_skip(state);
  if (!map) return;
  const Eigen::AlignedBox3d window = planning_window();
  Esdf esdf;
  esdf.compute(*map, window);  // buffers allocated once, as in the planner
  std::vector<double> ms;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    esdf.compute(*map, window);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    benchmark::ClobberMemory();
  }
  size_t obstacles = 0;
  for (size_t i = 0; i < esdf.grid().size(); ++i) obstacles += esdf.voxel_distance(esdf.grid().cell(i)) < 0;
  state.counters["median_ms"] = median(ms);
  state.counters["voxels"] = static_cast<double>(esdf.grid().size());
  state.counters["obstacles"] = static_cast<double>(obstacles);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(esdf.grid().size()));
}
BENCHMARK(esdf_compute)->Name("planning/esdf")->Unit(benchmark::kMillisecond);

void esdf_query(benchmark::State& state) {
  const OccupancyMap* map = flight_map_or_skip(state);
  if (!map) return;
  const Eigen::AlignedBox3d window = planning_window();
  Esdf esdf;
  esdf.compute(*map, window);
  std::mt19937 rng(11);
  std::vector<Eigen::Vector3d> points(1000);
  for (auto& p : points)
    for (int a = 0; a < 3; ++a)
      p[a] = std::uniform_real_distribution<double>(window.min()[a], window.max()[a])(rng);
  std::vector<double> ms;
  double sum = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    Eigen::Vector3d g;
    for (const auto& p : points) {
      sum += esdf.distance(p, &g);
      benchmark::DoNotOptimize(g);
    }
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  benchmark::DoNotOptimize(sum);
  state.counters["median_ms"] = median(ms);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(points.size()));
}
BENCHMARK(esdf_query)->Name("planning/esdf_query")->Unit(benchmark::kMicrosecond);

}  // namespace

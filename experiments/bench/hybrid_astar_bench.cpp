// Kinodynamic hybrid A*, the front end of the trajectory generation ("Flying to Image-Specified
// Objects: 3D Quadrotor Navigation via Cross-Graph Memory and Viewpoint Planning", Sec. V.B,
// after FUEL's KinodynamicAstar):
//   planning/hybrid_astar                plans of about 5 m from rest to rest on the voxel_grid
//                                        map of the whole recorded flight (built as safe_astar
//                                        builds its map), the default options, and body_fits of
//                                        map_safety (body radius + 0.1 m, unknown space blocked,
//                                        the exploration flying band) as the safety callback
//   planning/hybrid_astar_fuel_settings  the same with FUEL's 0.1 m closed-set cell and its
//                                        one-shot rule (optimal duration only), for comparison
// The pairs are picked once, untimed and independently of the planner under test: from each
// distinct recorded pose, up to three known-free goals 4.8 .. 5.2 m away at the same height
// (nearest 5 m first, 3 m apart) that geometric A* on the same body check connects with a path
// at most 1.25 times the straight distance (a 5 m plan, not a tour of the flat). Each iteration
// plans the next pair. median_ms is the median per plan (wall clock, as in the other
// per-decision benchmarks); reached, expansions and safety_checks (callback calls) are averages
// over the pairs; detours is the fraction of pairs whose straight segment is blocked.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "bench_scene.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/planning/grid_search.hpp"
#include "qnav/planning/map_safety.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/occupancy_map.hpp"
#include "qnav/trajectory/kinodynamic_astar.hpp"

using namespace qnav;
using namespace qnav::bench;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Pair {
  Eigen::Vector3d start, goal;
  MapSafety safety;
  bool detour = false;  // the straight segment is blocked
};

struct Scenario {
  std::unique_ptr<OccupancyMap> map;
  std::vector<Pair> pairs;
};

MapSafety safety_at(const Eigen::Vector3d& start) {
  MapSafety s;
  s.radius = default_settings().agent.body_radius + 0.1;
  s.unknown_is_free = false;
  s.start = start;
  s.min_z = 0.4;
  s.max_z = 2.2;
  return s;
}

bool segment_fits(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const MapSafety& s) {
  const int n = static_cast<int>(std::ceil((b - a).norm() / 0.05));
  for (int k = 0; k <= n; ++k)
    if (!body_fits(map, a + (b - a) * (static_cast<double>(k) / n), s)) return false;
  return true;
}

const Scenario& scenario() {
  static const Scenario sc = [] {
    Scenario out;
    StageConfig cfg = StageConfig::of_type("voxel_grid");
    cfg.key_path = "pipeline.occupancy_map";
    out.map = plugin_registry().create<OccupancyMap>(cfg, default_settings());
    const auto& frames = recorded_flight();
    for (const auto& f : frames) out.map->integrate(f.depth, f.pose, camera());
    const OccupancyMap& map = *out.map;
    const Eigen::AlignedBox3d known = map.known_bounds();
    // Recorded poses repeat eight times per room (the turns); each distinct one is a start.
    for (size_t i = 0; i < frames.size(); i += 8) {
      const Eigen::Vector3d a = frames[i].pose.position;
      const MapSafety s = safety_at(a);
      std::vector<Eigen::Vector3d> goals;
      for (double x = known.min().x(); x <= known.max().x(); x += 0.25)
        for (double y = known.min().y(); y <= known.max().y(); y += 0.25) {
          const Eigen::Vector3d b(x, y, a.z());
          const double d = (b - a).norm();
          if (d >= 4.8 && d <= 5.2 && map.state(b) == VoxelState::free && body_fits(map, b, s)) goals.push_back(b);
        }
      std::stable_sort(goals.begin(), goals.end(), [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
        return std::abs((u - a).norm() - 5.0) < std::abs((v - a).norm() - 5.0);
      });
      size_t taken = 0;
      for (size_t k = 0; k < goals.size() && k < 200; ++k) {
        const Eigen::Vector3d& b = goals[k];
        bool spread = true;  // up to three goals per start, in different directions
        for (size_t j = out.pairs.size() - taken; j < out.pairs.size(); ++j) spread &= (out.pairs[j].goal - b).norm() >= 3.0;
        if (!spread) continue;
        const GridShape grid = planning_grid(map, a, b, 0.5);
        const AStarResult geo = astar(grid, grid.cell_of(a), grid.cell_of(b), map_passable(map, grid, s), 400000);
        // A 5 m plan: the path may go around something, not through the next room but one.
        if (!geo.reached || geo.length > 1.25 * (b - a).norm()) continue;
        out.pairs.push_back({a, b, s, !segment_fits(map, a, b, s)});
        if (++taken == 3) break;
      }
    }
    return out;
  }();
  return sc;
}

void hybrid_astar(benchmark::State& state, const KinodynamicOptions& options) {
  const Scenario* sc = nullptr;
  try {
    sc = &scenario();
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  if (sc->pairs.empty()) {
    state.SkipWithError("no 5 m pair on the flight's map that geometric A* connects");
    return;
  }
  const OccupancyMap& map = *sc->map;
  std::vector<PositionCheck> checks;
  for (const auto& p : sc->pairs) {
    const MapSafety s = p.safety;
    checks.push_back([&map, s](const Eigen::Vector3d& q) { return body_fits(map, q, s); });
  }
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  std::vector<double> ms;
  std::vector<KinodynamicResult> last(sc->pairs.size());  // the latest plan of each pair
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i++ % sc->pairs.size();
    const Pair& p = sc->pairs[k];
    const auto t0 = std::chrono::steady_clock::now();
    last[k] = kinodynamic_astar(p.start, zero, zero, p.goal, zero, checks[k], options, 0.05);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    benchmark::DoNotOptimize(last[k].positions.data());
  }
  // Per pair (each planned at least once: the search is deterministic), averaged over pairs.
  double reached = 0, expansions = 0, safety_checks = 0, detours = 0, planned = 0;
  for (size_t k = 0; k < sc->pairs.size() && k < i; ++k) {
    planned += 1;
    reached += last[k].reached ? 1 : 0;
    expansions += static_cast<double>(last[k].expansions);
    safety_checks += static_cast<double>(last[k].safety_checks);
    detours += sc->pairs[k].detour ? 1 : 0;
  }
  state.counters["median_ms"] = median(ms);
  state.counters["pairs"] = planned;
  state.counters["detours"] = detours / std::max(planned, 1.0);
  state.counters["reached"] = reached / std::max(planned, 1.0);
  state.counters["expansions"] = expansions / std::max(planned, 1.0);
  state.counters["safety_checks"] = safety_checks / std::max(planned, 1.0);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_CAPTURE(hybrid_astar, defaults, KinodynamicOptions{})
    ->Name("planning/hybrid_astar")
    ->Unit(benchmark::kMillisecond);

// FUEL's closed-set cell (0.1 m) and one-shot rule (the optimal duration or nothing), for the
// comparison in kinodynamic_astar.cpp.
KinodynamicOptions fuel_settings() {
  KinodynamicOptions o;
  o.resolution = 0.1;
  o.shot_stretch = 1.0;
  return o;
}
BENCHMARK_CAPTURE(hybrid_astar, fuel_settings, fuel_settings())
    ->Name("planning/hybrid_astar_fuel_settings")
    ->Iterations(30)  // ~20 ms a plan: every pair at least once, in under a second
    ->Unit(benchmark::kMillisecond);

}  // namespace

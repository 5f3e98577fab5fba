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
#include "planning_pairs.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/planning/grid_search.hpp"
#include "qnav/planning/map_safety.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/occupancy_map.hpp"
#include "qnav/trajectory/kinodynamic_astar.hpp"

using namespace qnav;
using namespace qnav::bench;

namespace {

void hybrid_astar(benchmark::State& state, const KinodynamicOptions& options) {
  const Scenario* sc = nullptr;
  try {
    sc = &planning_pairs();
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

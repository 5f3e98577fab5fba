// planning/full: one whole decision of the `bspline` planner plugin ("Flying to Image-Specified
// Objects: 3D Quadrotor Navigation via Cross-Graph Memory and Viewpoint Planning", Sec. V.B):
// geometric route, ESDF over the window, hybrid A*, B-spline fit + Ceres optimisation,
// feasibility pass, collision check and yaw, from rest, on the 5 m pairs of planning_pairs()
// (voxel_grid map of the whole recorded flight). planning/full_astar_follower is the baseline
// planner on the same pairs. median_ms per plan; planned = fraction of pairs with a trajectory.
// planning/in_flight_check: the check bspline runs after every frame of a flight
// (qnav::ReferenceWatch::still_clear over the committed 1.5 s of each pair's reference, from its
// start: the most samples it ever tests); median_ms per check.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <string>
#include <vector>

#include "bench_scene.hpp"
#include "planning_pairs.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/planning/reference_watch.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/trajectory_planner.hpp"

using namespace qnav;
using namespace qnav::bench;

namespace {

void full_plan(benchmark::State& state, const std::string& type) {
  const Scenario* sc = nullptr;
  std::unique_ptr<TrajectoryPlanner> planner;
  try {
    sc = &planning_pairs();
    StageConfig cfg = StageConfig::of_type(type);
    cfg.key_path = "pipeline.trajectory_planner";
    planner = plugin_registry().create<TrajectoryPlanner>(cfg, default_settings());
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  if (sc->pairs.empty()) {
    state.SkipWithError("no 5 m pair on the flight's map");
    return;
  }
  std::vector<double> ms;
  size_t i = 0, planned = 0;
  for (auto _ : state) {
    const Pair& p = sc->pairs[i++ % sc->pairs.size()];
    planner->reset();  // every plan from rest, nothing to continue
    PlannerInput in;
    in.start = Pose::from_position_yaw(p.start, 0.0);
    in.goal.position = p.goal;
    in.goal.yaw = 1.0;
    in.map = sc->map.get();
    const auto t0 = std::chrono::steady_clock::now();
    const Trajectory t = planner->plan(in);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    planned += t.samples.size() >= 2 ? 1 : 0;
    benchmark::DoNotOptimize(t.samples.data());
  }
  state.counters["median_ms"] = median(ms);
  state.counters["planned"] = static_cast<double>(planned) / static_cast<double>(std::max<size_t>(i, 1));
  state.SetItemsProcessed(state.iterations());
}
void in_flight_check(benchmark::State& state) {
  const Scenario* sc = nullptr;
  std::vector<Trajectory> refs;
  try {
    sc = &planning_pairs();
    StageConfig cfg = StageConfig::of_type("bspline");
    cfg.key_path = "pipeline.trajectory_planner";
    auto planner = plugin_registry().create<TrajectoryPlanner>(cfg, default_settings());
    for (const Pair& p : sc->pairs) {
      planner->reset();
      PlannerInput in;
      in.start = Pose::from_position_yaw(p.start, 0.0);
      in.goal.position = p.goal;
      in.map = sc->map.get();
      Trajectory t = planner->plan(in);
      if (t.samples.size() >= 2) refs.push_back(std::move(t));
    }
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  if (refs.empty()) {
    state.SkipWithError("no planned reference on the flight's map");
    return;
  }
  const Settings& s = default_settings();
  ReferenceWatch watch({s.agent.body_radius + 0.05, 0.5 * s.map.resolution});  // bspline's
  std::vector<double> ms;
  size_t i = 0, clear = 0;
  for (auto _ : state) {
    const Trajectory& t = refs[i++ % refs.size()];
    state.PauseTiming();
    watch.watch(t, *sc->map);
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    clear += watch.still_clear(t, 0.0, *sc->map) ? 1 : 0;
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  state.counters["median_ms"] = median(ms);
  state.counters["clear"] = static_cast<double>(clear) / static_cast<double>(std::max<size_t>(i, 1));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(in_flight_check)->Name("planning/in_flight_check")->Unit(benchmark::kMillisecond);

BENCHMARK_CAPTURE(full_plan, bspline, std::string("bspline"))->Name("planning/full")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(full_plan, astar_follower, std::string("astar_follower"))
    ->Name("planning/full_astar_follower")
    ->Unit(benchmark::kMillisecond);

}  // namespace

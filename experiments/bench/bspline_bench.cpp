// The B-spline back end of the trajectory generation ("Flying to Image-Specified Objects: 3D
// Quadrotor Navigation via Cross-Graph Memory and Viewpoint Planning", Sec. V.B, Eq. 5, after
// FUEL): UniformBspline::fit of the front-end samples + optimize_bspline (jerk, velocity and
// acceleration hinges, distance term), default options (v_max = a_max = 2, d_safe = 0.5 m,
// 4 samples per knot interval, 5 ms solver cap), one core.
//   planning/bspline_optimize           5 m plans (rest to rest) on the voxel_grid map of the whole
//                                       recorded flight (built as safe_astar builds its map): the
//                                       pairs of planning/hybrid_astar (from each distinct recorded
//                                       pose, the nearest-5 m known-free goal geometric A* reaches),
//                                       seeded by kinodynamic hybrid A* sampled every 0.15 s, the
//                                       distance from an Esdf over the path's box + 1.5 m
//                                       (computed untimed, as the planner computes it once per plan)
//   planning/bspline_optimize/analytic  a 5 m L through a 1 m doorway in a wall (1.5 m along +y, then
//                                       3.5 m along +x through the door), sampled at 1.5 m/s every
//                                       0.15 s, with the wall's exact distance field
// median_ms: fit + optimise per plan (the goal: <= 2 ms). feasibility_ms: the feasibility pass
// after it (not in median_ms); iterations, control points, clearance and the share of plans the
// pass delivers feasible are counters.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <vector>

#include "bench_scene.hpp"
#include "planning_pairs.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/planning/grid_search.hpp"
#include "qnav/planning/map_safety.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/occupancy_map.hpp"
#include "qnav/trajectory/bspline_feasibility.hpp"
#include "qnav/trajectory/bspline_optimizer.hpp"
#include "qnav/trajectory/esdf.hpp"
#include "qnav/trajectory/kinodynamic_astar.hpp"
#include "qnav/trajectory/uniform_bspline.hpp"

using namespace qnav;
using namespace qnav::bench;

namespace {

constexpr double kInterval = 0.15;

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct Plan {
  std::vector<Eigen::Vector3d> points;  // front-end samples every `interval` seconds
  double interval = kInterval;
  DistanceQuery distance;
};

double min_clearance(const UniformBspline& s, const DistanceQuery& d) {
  double m = std::numeric_limits<double>::infinity();
  const int n = 20 * s.num_segments();
  for (int k = 0; k <= n; ++k) m = std::min(m, d(s.position(s.duration() * k / n), nullptr));
  return m;
}

// Each iteration fits and optimises the next plan (timed), then runs the feasibility pass (timed apart).
void run_plans(benchmark::State& state, const std::vector<Plan>& plans) {
  const BsplineOptimizerOptions options;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  std::vector<double> ms, feas_ms;
  double iterations = 0, points = 0, clearance = 0, feasible = 0;
  size_t i = 0;
  for (auto _ : state) {
    const Plan& p = plans[i++ % plans.size()];
    const auto t0 = std::chrono::steady_clock::now();
    UniformBspline s = UniformBspline::fit(p.points, p.interval, zero, zero, zero, zero);
    const BsplineOptimizerReport r = optimize_bspline(s, p.distance, options);
    ms.push_back(ms_since(t0));
    const auto t1 = std::chrono::steady_clock::now();
    const FeasibilityResult f = enforce_feasibility(s, p.distance, options);
    feas_ms.push_back(ms_since(t1));
    state.PauseTiming();
    iterations += r.iterations;
    points += static_cast<double>(s.control_points().rows());
    clearance += min_clearance(s, p.distance);
    feasible += f.feasible ? 1 : 0;
    state.ResumeTiming();
  }
  const double n = static_cast<double>(std::max<size_t>(i, 1));
  state.counters["median_ms"] = median(ms);
  state.counters["feasibility_ms"] = median(feas_ms);
  state.counters["plans"] = static_cast<double>(plans.size());
  state.counters["iterations"] = iterations / n;
  state.counters["control_points"] = points / n;
  state.counters["min_clearance_m"] = clearance / n;
  state.counters["feasible"] = feasible / n;
  state.SetItemsProcessed(state.iterations());
}

// ---- the recorded flight's map -------------------------------------------------------------

struct MapScenario {
  std::vector<std::unique_ptr<Esdf>> fields;
  std::vector<Plan> plans;
};

// The 5 m pairs of planning/hybrid_astar (planning_pairs()), each seeded by hybrid A* and
// given an ESDF over its window (all untimed).
const MapScenario& map_scenario() {
  static const MapScenario sc = [] {
    MapScenario out;
    const Scenario& pairs = planning_pairs();
    const OccupancyMap& map = *pairs.map;
    const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
    for (const Pair& p : pairs.pairs) {
      const MapSafety s = p.safety;
      const KinodynamicResult front = kinodynamic_astar(
          p.start, zero, zero, p.goal, zero, [&map, s](const Eigen::Vector3d& q) { return body_fits(map, q, s); },
          KinodynamicOptions{}, kInterval);
      if (!front.reached || front.positions.size() < 2) continue;
      Eigen::AlignedBox3d box;
      for (const auto& q : front.positions) box.extend(q);
      box.min() -= Eigen::Vector3d::Constant(1.5);
      box.max() += Eigen::Vector3d::Constant(1.5);
      auto field = std::make_unique<Esdf>();
      field->compute(map, box);
      const Esdf* f = field.get();
      out.fields.push_back(std::move(field));
      out.plans.push_back({front.positions, front.sample_dt,
                           [f](const Eigen::Vector3d& q, Eigen::Vector3d* g) { return f->distance(q, g); }});
    }
    return out;
  }();
  return sc;
}

void bspline_optimize_map(benchmark::State& state) {
  const MapScenario* sc = nullptr;
  try {
    sc = &map_scenario();
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  if (sc->plans.empty()) {
    state.SkipWithError("no 5 m pair on the flight's map that hybrid A* connects");
    return;
  }
  run_plans(state, sc->plans);
}
BENCHMARK(bspline_optimize_map)->Name("planning/bspline_optimize")->Unit(benchmark::kMillisecond);

// ---- the analytic doorway --------------------------------------------------------------------

// Signed distance to an axis-aligned box and its gradient (outside: to the nearest face, edge or
// corner; inside: minus the depth to the nearest face).
double box_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, Eigen::Vector3d* g) {
  const Eigen::Vector3d c = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
  const Eigen::Vector3d d = (p - c).cwiseAbs() - h;
  const Eigen::Vector3d sign = (p - c).cwiseSign();
  const Eigen::Vector3d out = d.cwiseMax(0.0);
  const double n = out.norm();
  if (n > 0.0) {
    if (g) *g = out.cwiseProduct(sign) / n;
    return n;
  }
  Eigen::Index axis;
  const double depth = d.maxCoeff(&axis);  // <= 0
  if (g) {
    g->setZero();
    (*g)[axis] = sign[axis] != 0.0 ? sign[axis] : 1.0;
  }
  return depth;
}

// A wall at x in [3.9, 4.1] spanning y in [-2, 6], z in [0, 3], with a 1 m door at y in [1.5, 2.5].
double doorway_distance(const Eigen::Vector3d& p, Eigen::Vector3d* g) {
  Eigen::Vector3d g1, g2;
  const double d1 = box_distance(p, {3.9, -2.0, 0.0}, {4.1, 1.5, 3.0}, g ? &g1 : nullptr);
  const double d2 = box_distance(p, {3.9, 2.5, 0.0}, {4.1, 6.0, 3.0}, g ? &g2 : nullptr);
  if (g) *g = d1 < d2 ? g1 : g2;
  return std::min(d1, d2);
}

std::vector<Plan> doorway_plans() {
  const std::vector<Eigen::Vector3d> corners = {{2.5, 0.5, 1.2}, {2.5, 2.0, 1.2}, {6.0, 2.0, 1.2}};
  const double step = 1.5 * kInterval;
  Plan p;
  double carry = 0.0;
  for (size_t i = 0; i + 1 < corners.size(); ++i) {
    const Eigen::Vector3d d = corners[i + 1] - corners[i];
    const double len = d.norm();
    double s = carry;
    for (; s < len; s += step) p.points.push_back(corners[i] + d * (s / len));
    carry = s - len;
  }
  p.points.push_back(corners.back());
  p.distance = doorway_distance;
  return {p};
}

void bspline_optimize_analytic(benchmark::State& state) {
  static const std::vector<Plan> plans = doorway_plans();
  run_plans(state, plans);
}
BENCHMARK(bspline_optimize_analytic)->Name("planning/bspline_optimize/analytic")->Unit(benchmark::kMillisecond);

}  // namespace

// Kinodynamic hybrid A* (the front end of the trajectory generation): paths through a doorway
// and a room of pillars that are safe between the samples and within the limits, the start
// state honoured (also moving away from the goal) and the goal velocity, no path through a
// closed wall, the expansion budget, the heuristic being the exact optimum of the unconstrained
// problem (so admissible, also against found paths), the one-shot (optimal, or slowed down to
// fit the limits), the near-goal fallback, the cost bookkeeping, the optional time dimension,
// and bad inputs and options.
#include "qnav/trajectory/kinodynamic_astar.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "planning/planning_maps.hpp"
#include "qnav/error.hpp"
#include "qnav/planning/map_safety.hpp"

namespace qnav {
namespace {

using test::TestGrid;

const Eigen::Vector3d kZero = Eigen::Vector3d::Zero();

MapSafety body(const Eigen::Vector3d& start, double radius = 0.3) {
  MapSafety s;
  s.radius = radius;
  s.start = start;
  return s;
}

PositionCheck checker(const OccupancyMap& map, const MapSafety& s) {
  return [&map, s](const Eigen::Vector3d& p) { return body_fits(map, p, s); };
}

// Cubic Hermite interpolation between two samples (exact within one constant-acceleration piece).
Eigen::Vector3d hermite(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& p1,
                        const Eigen::Vector3d& v1, double h, double u) {
  const double u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * h * v0 + (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * h * v1;
}

// Everything a found path must satisfy: it starts at the start state, ends at the goal state,
// the samples are evenly spaced and consistent with their velocities, within the per-axis limits,
// safe at every sample with 5 mm less than the planning radius and between samples with 2 cm
// less (the search checks points at most v_max * check_step = 0.1 m apart, not the samples, so
// between two of them the body may pass up to 4.2 mm closer to a voxel than at either: the
// sagitta of a 0.1 m chord of the 0.3 m ball).
void expect_valid_path(const KinodynamicResult& r, const OccupancyMap& map, const Eigen::Vector3d& start_p,
                       const Eigen::Vector3d& start_v, const Eigen::Vector3d& goal_p, const Eigen::Vector3d& goal_v,
                       const KinodynamicOptions& o, double sample_dt) {
  ASSERT_TRUE(r.reached);
  ASSERT_GE(r.positions.size(), 2u);
  ASSERT_EQ(r.velocities.size(), r.positions.size());
  ASSERT_EQ(r.accelerations.size(), r.positions.size());
  EXPECT_EQ(r.positions.front(), start_p);
  EXPECT_EQ(r.velocities.front(), start_v);
  EXPECT_LT((r.positions.back() - goal_p).norm(), 1e-9);
  EXPECT_LT((r.velocities.back() - goal_v).norm(), 1e-9);
  EXPECT_GT(r.sample_dt, 0.0);
  EXPECT_LE(r.sample_dt, sample_dt + 1e-12);
  EXPECT_NEAR(r.sample_dt * static_cast<double>(r.positions.size() - 1), r.duration, 1e-9);
  EXPECT_GT(r.cost, o.time_weight * r.duration - 1e-9);

  const MapSafety strict = body(start_p, 0.295), loose = body(start_p, 0.28);
  const double h = r.sample_dt;
  for (size_t k = 0; k < r.positions.size(); ++k) {
    EXPECT_TRUE(body_fits(map, r.positions[k], strict)) << "sample " << k << " at " << r.positions[k].transpose();
    EXPECT_LE(r.velocities[k].cwiseAbs().maxCoeff(), o.v_max + 1e-6) << "sample " << k;
    EXPECT_LE(r.accelerations[k].cwiseAbs().maxCoeff(), o.a_max + 1e-6) << "sample " << k;
    if (k + 1 == r.positions.size()) continue;
    // Positions follow from velocities (trapezoid rule: exact for linear velocity, close for the
    // one-shot's quadratic one at this step).
    const Eigen::Vector3d mean_v = 0.5 * (r.velocities[k] + r.velocities[k + 1]);
    EXPECT_LT(((r.positions[k + 1] - r.positions[k]) / h - mean_v).norm(), 0.05) << "sample " << k;
    for (int j = 1; j < 8; ++j) {
      const Eigen::Vector3d q =
          hermite(r.positions[k], r.velocities[k], r.positions[k + 1], r.velocities[k + 1], h, j / 8.0);
      EXPECT_TRUE(body_fits(map, q, loose)) << "between samples " << k << " and " << k + 1 << " at " << q.transpose();
    }
  }
}

TEST(KinodynamicAstar, ReachesGoalThroughDoorway) {
  TestGrid g;
  test::wall_room(g, 1.0);
  // The straight line at y = 0.8 hits the wall; the doorway spans y 1.5 .. 2.5.
  const Eigen::Vector3d a(2.0, 0.8, 1.2), b(6.0, 0.8, 1.2);
  const KinodynamicOptions o;
  const KinodynamicResult r = kinodynamic_astar(a, kZero, kZero, b, kZero, checker(g, body(a)), o, 0.02);
  expect_valid_path(r, g, a, kZero, b, kZero, o, 0.02);
  // It crossed the wall plane inside the doorway, where the body fits (y 1.75 .. 2.25).
  bool crossed = false;
  for (size_t k = 0; k + 1 < r.positions.size(); ++k)
    if (r.positions[k].x() < 4.0 && r.positions[k + 1].x() >= 4.0) {
      crossed = true;
      EXPECT_GT(r.positions[k].y(), 1.7);
      EXPECT_LT(r.positions[k].y(), 2.3);
    }
  EXPECT_TRUE(crossed);
  EXPECT_GT(r.expansions, 1u);
  EXPECT_GT(r.safety_checks, 0u);
}

TEST(KinodynamicAstar, StartStateMovingAwayFromGoal) {
  TestGrid g;
  test::wall_room(g, 1.0);
  const Eigen::Vector3d a(2.0, 0.8, 1.2), b(6.0, 0.8, 1.2);
  // 1.5 m/s towards the far wall (x = 0) and a little upwards, accelerating away as well.
  const Eigen::Vector3d v(-1.5, 0.0, 0.3), acc(-1.0, 0.0, 0.0);
  const KinodynamicOptions o;
  const KinodynamicResult r = kinodynamic_astar(a, v, acc, b, kZero, checker(g, body(a)), o, 0.02);
  expect_valid_path(r, g, a, v, b, kZero, o, 0.02);
  // It keeps moving away at first (the velocity cannot jump).
  ASSERT_GE(r.positions.size(), 3u);
  EXPECT_LT(r.positions[1].x(), a.x());
}

TEST(KinodynamicAstar, GoalVelocityIsHonoured) {
  TestGrid g;
  test::wall_room(g, 1.0);
  const Eigen::Vector3d a(1.0, 2.0, 1.2), b(6.0, 2.0, 1.2), vb(1.0, 0.0, 0.0);
  const KinodynamicOptions o;
  const KinodynamicResult r = kinodynamic_astar(a, kZero, kZero, b, vb, checker(g, body(a)), o, 0.02);
  expect_valid_path(r, g, a, kZero, b, vb, o, 0.02);
}

TEST(KinodynamicAstar, ThroughClutteredRoom) {
  TestGrid g;
  test::cluttered_room(g);
  const Eigen::Vector3d a(0.5, 3.0, 1.2), b(7.5, 3.0, 1.2);
  const KinodynamicOptions o;
  const KinodynamicResult r = kinodynamic_astar(a, kZero, kZero, b, kZero, checker(g, body(a)), o, 0.02);
  expect_valid_path(r, g, a, kZero, b, kZero, o, 0.02);
}

TEST(KinodynamicAstar, ClosedWallGivesEmptyResult) {
  TestGrid g;
  test::wall_room(g, 0.0);
  const Eigen::Vector3d a(2.0, 2.0, 1.2), b(6.0, 2.0, 1.2);
  const KinodynamicOptions o;
  const KinodynamicResult r = kinodynamic_astar(a, kZero, kZero, b, kZero, checker(g, body(a)), o, 0.02);
  EXPECT_FALSE(r.reached);
  EXPECT_TRUE(r.empty());
  EXPECT_TRUE(r.velocities.empty());
  EXPECT_GT(r.expansions, 100u);  // it did search, and gave up without an error
  EXPECT_LE(r.expansions, o.max_expansions);
}

TEST(KinodynamicAstar, MaxExpansionsLimitsTheSearch) {
  TestGrid g;
  test::wall_room(g, 1.0);
  const Eigen::Vector3d a(2.0, 0.8, 1.2), b(6.0, 0.8, 1.2);
  KinodynamicOptions o;
  const KinodynamicResult full = kinodynamic_astar(a, kZero, kZero, b, kZero, checker(g, body(a)), o, 0.05);
  ASSERT_TRUE(full.reached);
  ASSERT_GT(full.expansions, 3u);
  o.max_expansions = 3;
  const KinodynamicResult r = kinodynamic_astar(a, kZero, kZero, b, kZero, checker(g, body(a)), o, 0.05);
  EXPECT_TRUE(r.empty());
  EXPECT_FALSE(r.reached);
  EXPECT_EQ(r.expansions, 3u);
  EXPECT_LT(r.safety_checks, full.safety_checks);
}

TEST(KinodynamicAstar, HeuristicIsTheUnconstrainedOptimum) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-5.0, 5.0), vel(-2.0, 2.0);
  const auto random3 = [&](auto& d) { return Eigen::Vector3d(d(rng), d(rng), d(rng)); };
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector3d p0 = random3(pos), p1 = trial % 10 == 0 ? p0 : random3(pos);
    const Eigen::Vector3d v0 = random3(vel), v1 = trial % 7 == 0 ? Eigen::Vector3d::Zero() : random3(vel);
    const double rho = trial % 2 ? 10.0 : 1.0;
    const DoubleIntegratorOptimum h = double_integrator_optimum(p0, v0, p1, v1, rho);
    ASSERT_TRUE(std::isfinite(h.cost)) << "trial " << trial;
    ASSERT_GT(h.duration, 0.0) << "trial " << trial;
    EXPECT_NEAR(double_integrator_cost(p0, v0, p1, v1, h.duration, rho), h.cost, 1e-9 * (1 + h.cost));
    // No one-shot of any duration is cheaper (admissible), and the best of a fine sweep is no
    // better than the closed form (it is the optimum, not just a bound).
    double sweep = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= 4000; ++i) {
      const double T = 1e-2 * std::pow(1e4, i / 4000.0);
      const double c = double_integrator_cost(p0, v0, p1, v1, T, rho);
      EXPECT_GE(c, h.cost - 1e-9 * (1 + h.cost)) << "trial " << trial << " T " << T;
      sweep = std::min(sweep, c);
    }
    EXPECT_LE(sweep, h.cost * (1 + 1e-4) + 1e-9) << "trial " << trial;
  }
  // At the goal state nothing is left to pay.
  const DoubleIntegratorOptimum zero = double_integrator_optimum(Eigen::Vector3d(1, 2, 3), kZero, Eigen::Vector3d(1, 2, 3), kZero, 10.0);
  EXPECT_EQ(zero.cost, 0.0);
  EXPECT_EQ(zero.duration, 0.0);
}

TEST(KinodynamicAstar, HeuristicNeverExceedsFoundCost) {
  // Free space, no inflation: the cost of any path found is at least the heuristic of its start.
  const PositionCheck free_space = [](const Eigen::Vector3d&) { return true; };
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-4.0, 4.0), vel(-1.5, 1.5);
  KinodynamicOptions o;
  o.heuristic_weight = 1.0;
  o.shot_distance = 1.5;  // force some primitives before the one-shot
  o.max_expansions = 5000;
  int found = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d p0(pos(rng), pos(rng), pos(rng)), p1(pos(rng), pos(rng), pos(rng));
    const Eigen::Vector3d v0(vel(rng), vel(rng), vel(rng));
    const KinodynamicResult r = kinodynamic_astar(p0, v0, kZero, p1, kZero, free_space, o, 0.05);
    if (!r.reached) continue;
    ++found;
    const double h = double_integrator_optimum(p0, v0, p1, kZero, o.time_weight).cost;
    EXPECT_GE(r.cost, h - 1e-9) << "trial " << trial;
  }
  EXPECT_GE(found, 15);
}

TEST(KinodynamicAstar, OneShotFromTheStartInFreeSpace) {
  const PositionCheck free_space = [](const Eigen::Vector3d&) { return true; };
  const Eigen::Vector3d a(0, 0, 1), b(2, 1, 1.5);
  // rho = 2: the optimal rest-to-rest cubic starts with |a| = sqrt(rho) < a_max, so it fits.
  KinodynamicOptions o;
  o.time_weight = 2.0;
  o.shot_stretch = 1.0;
  const KinodynamicResult r = kinodynamic_astar(a, kZero, kZero, b, kZero, free_space, o, 0.05);
  ASSERT_TRUE(r.reached);
  EXPECT_EQ(r.expansions, 1u);
  const DoubleIntegratorOptimum h = double_integrator_optimum(a, kZero, b, kZero, o.time_weight);
  EXPECT_NEAR(r.duration, h.duration, 1e-9);
  EXPECT_NEAR(r.cost, h.cost, 1e-9);
}

TEST(KinodynamicAstar, SlowerOneShotWhenTheOptimalOneBreaksTheLimits) {
  const PositionCheck free_space = [](const Eigen::Vector3d&) { return true; };
  const Eigen::Vector3d a(0, 0, 1), b(2, 1, 1.5);
  // rho = 10: the optimal cubic starts with |a| = sqrt(10), 2.8 m/s^2 along x > a_max.
  KinodynamicOptions o;
  const DoubleIntegratorOptimum h = double_integrator_optimum(a, kZero, b, kZero, o.time_weight);
  const KinodynamicResult r = kinodynamic_astar(a, kZero, kZero, b, kZero, free_space, o, 0.01);
  ASSERT_TRUE(r.reached);
  EXPECT_EQ(r.expansions, 1u);  // still the one-shot from the start, slower
  EXPECT_GT(r.duration, h.duration * 1.2);
  EXPECT_LE(r.duration, h.duration * o.shot_stretch + 1e-9);
  EXPECT_GT(r.cost, h.cost);
  for (const auto& acc : r.accelerations) EXPECT_LE(acc.cwiseAbs().maxCoeff(), o.a_max + 1e-6);
  // FUEL's rule (the optimal duration or nothing) has to search for an approach state instead.
  o.shot_stretch = 1.0;
  const KinodynamicResult fuel = kinodynamic_astar(a, kZero, kZero, b, kZero, free_space, o, 0.01);
  ASSERT_TRUE(fuel.reached);
  EXPECT_GT(fuel.expansions, 1u);
  for (const auto& acc : fuel.accelerations) EXPECT_LE(acc.cwiseAbs().maxCoeff(), o.a_max + 1e-6);
}

TEST(KinodynamicAstar, NearGoalFallbackWhenNoOneShotSucceeds) {
  // No one-shot is ever tried (shot_distance 0): when the budget runs out, the path ends at the
  // expanded state closest to the goal within goal_tolerance, marked not reached.
  const PositionCheck free_space = [](const Eigen::Vector3d&) { return true; };
  const Eigen::Vector3d a(0, 0, 1), b(3, 1, 1);
  KinodynamicOptions o;
  o.shot_distance = 0.0;
  o.max_expansions = 300;
  const KinodynamicResult r = kinodynamic_astar(a, kZero, kZero, b, kZero, free_space, o, 0.05);
  EXPECT_FALSE(r.reached);
  ASSERT_FALSE(r.empty());
  EXPECT_EQ(r.positions.front(), a);
  EXPECT_LE((r.positions.back() - b).norm(), o.goal_tolerance);
  EXPECT_GT(r.duration, 0.0);
  EXPECT_EQ(r.expansions, o.max_expansions);
  // With no tolerance there is nothing to return.
  o.goal_tolerance = 0.0;
  EXPECT_TRUE(kinodynamic_astar(a, kZero, kZero, b, kZero, free_space, o, 0.05).empty());
}

TEST(KinodynamicAstar, CostMatchesTheSampledTrajectory) {
  TestGrid g;
  test::wall_room(g, 1.0);
  const Eigen::Vector3d a(2.0, 0.8, 1.2), b(6.0, 0.8, 1.2);
  const KinodynamicOptions o;
  const KinodynamicResult r = kinodynamic_astar(a, kZero, kZero, b, kZero, checker(g, body(a)), o, 0.002);
  ASSERT_TRUE(r.reached);
  double effort = 0.0;  // trapezoid rule over the sampled accelerations
  for (size_t k = 0; k + 1 < r.accelerations.size(); ++k)
    effort += 0.5 * (r.accelerations[k].squaredNorm() + r.accelerations[k + 1].squaredNorm()) * r.sample_dt;
  EXPECT_NEAR(r.cost, o.time_weight * r.duration + effort, 0.02 * r.cost);
}

TEST(KinodynamicAstar, UnsafeOrInvalidInputsGiveEmptyResults) {
  TestGrid g;
  test::wall_room(g, 1.0);
  const Eigen::Vector3d a(2.0, 0.8, 1.2), b(6.0, 0.8, 1.2), in_wall(4.0, 0.8, 1.2);
  const KinodynamicOptions o;
  const auto plan = [&](const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& p1,
                        const Eigen::Vector3d& v1) {
    return kinodynamic_astar(p0, v0, kZero, p1, v1, checker(g, body(p0)), o, 0.05);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(plan(in_wall, kZero, b, kZero).empty());  // unsafe start
  EXPECT_TRUE(plan(a, kZero, in_wall, kZero).empty());  // unsafe goal
  EXPECT_TRUE(plan(a, Eigen::Vector3d(nan, 0, 0), b, kZero).empty());
  EXPECT_TRUE(plan(Eigen::Vector3d(2, nan, 1), kZero, b, kZero).empty());
  EXPECT_TRUE(plan(a, kZero, Eigen::Vector3d(6, 0.8, std::numeric_limits<double>::infinity()), kZero).empty());
  EXPECT_TRUE(plan(a, kZero, b, Eigen::Vector3d(o.v_max + 0.5, 0, 0)).empty());  // goal faster than allowed
  EXPECT_EQ(plan(in_wall, kZero, b, kZero).expansions, 0u);
}

TEST(KinodynamicAstar, InvalidOptionsThrowNamingTheOption) {
  const PositionCheck free_space = [](const Eigen::Vector3d&) { return true; };
  const Eigen::Vector3d a(0, 0, 1), b(2, 0, 1);
  const auto expect_error = [&](const KinodynamicOptions& o, double dt, const std::string& name) {
    try {
      kinodynamic_astar(a, kZero, kZero, b, kZero, free_space, o, dt);
      ADD_FAILURE() << "no error for " << name;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  const KinodynamicOptions base;
  auto with = [&](auto change) {
    KinodynamicOptions o = base;
    change(o);
    return o;
  };
  expect_error(with([](auto& o) { o.v_max = 0.0; }), 0.05, "v_max");
  expect_error(with([](auto& o) { o.v_max = -1.0; }), 0.05, "v_max");
  expect_error(with([](auto& o) { o.a_max = std::numeric_limits<double>::quiet_NaN(); }), 0.05, "a_max");
  expect_error(with([](auto& o) { o.max_tau = 0.0; }), 0.05, "max_tau");
  expect_error(with([](auto& o) { o.accel_steps = 0; }), 0.05, "accel_steps");
  expect_error(with([](auto& o) { o.tau_steps = 0; }), 0.05, "tau_steps");
  expect_error(with([](auto& o) { o.time_weight = 0.0; }), 0.05, "time_weight");
  expect_error(with([](auto& o) { o.heuristic_weight = -1.0; }), 0.05, "heuristic_weight");
  expect_error(with([](auto& o) { o.resolution = 0.0; }), 0.05, "resolution");
  expect_error(with([](auto& o) { o.time_resolution = -1.0; }), 0.05, "time_resolution");
  expect_error(with([](auto& o) { o.check_step = 0.0; }), 0.05, "check_step");
  expect_error(with([](auto& o) { o.shot_distance = -1.0; }), 0.05, "shot_distance");
  expect_error(with([](auto& o) { o.shot_stretch = 0.5; }), 0.05, "shot_stretch");
  expect_error(with([](auto& o) { o.goal_tolerance = -0.1; }), 0.05, "goal_tolerance");
  expect_error(with([](auto& o) { o.max_expansions = 0; }), 0.05, "max_expansions");
  expect_error(base, 0.0, "sample_dt");
  EXPECT_THROW(kinodynamic_astar(a, kZero, kZero, b, kZero, PositionCheck{}, base, 0.05), Error);
}

TEST(KinodynamicAstar, TimeDimensionStillFindsThePath) {
  TestGrid g;
  test::wall_room(g, 1.0);
  const Eigen::Vector3d a(2.0, 0.8, 1.2), b(6.0, 0.8, 1.2);
  KinodynamicOptions o;
  o.time_resolution = 0.8;  // FUEL's setting
  o.accel_steps = 4;        // and its half-a_max lattice
  const KinodynamicResult r = kinodynamic_astar(a, kZero, kZero, b, kZero, checker(g, body(a)), o, 0.02);
  expect_valid_path(r, g, a, kZero, b, kZero, o, 0.02);
}

}  // namespace
}  // namespace qnav

// The B-spline optimisation of Eq. 5 of "Flying to Image-Specified Objects: 3D Quadrotor
// Navigation via Cross-Graph Memory and Viewpoint Planning" (Sec. V.B, after FUEL), the
// feasibility pass and the yaw profile: analytic gradients against central differences, what
// optimisation achieves (less jerk, no limit violations, obstacles cleared, start state kept)
// and the errors. Obstacles are analytic DistanceQuery fields (a wall, a sphere).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "qnav/error.hpp"
#include "qnav/trajectory/bspline_feasibility.hpp"
#include "qnav/trajectory/bspline_optimizer.hpp"
#include "qnav/trajectory/yaw_profile.hpp"

using namespace qnav;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Points along a polyline at constant `speed`, every `ts` seconds (the last one at the end).
std::vector<Eigen::Vector3d> sample_polyline(const std::vector<Eigen::Vector3d>& corners, double speed, double ts) {
  std::vector<Eigen::Vector3d> out;
  double carry = 0.0;  // distance into the current leg where the next sample lies
  for (size_t i = 0; i + 1 < corners.size(); ++i) {
    const Eigen::Vector3d d = corners[i + 1] - corners[i];
    const double len = d.norm();
    double s = carry;
    for (; s < len; s += speed * ts) out.push_back(corners[i] + d * (s / len));
    carry = s - len;
  }
  out.push_back(corners.back());
  return out;
}

// An L: 1.5 m along +y, then 3.5 m along +x (5 m).
std::vector<Eigen::Vector3d> l_path(double speed, double ts) {
  return sample_polyline({{2.5, 0.5, 1.0}, {2.5, 2.0, 1.0}, {6.0, 2.0, 1.0}}, speed, ts);
}

UniformBspline fit_rest(const std::vector<Eigen::Vector3d>& pts, double ts, const Eigen::Vector3d& v0 = Eigen::Vector3d::Zero(),
                        const Eigen::Vector3d& a0 = Eigen::Vector3d::Zero()) {
  const Eigen::Vector3d z = Eigen::Vector3d::Zero();
  return UniformBspline::fit(pts, ts, v0, a0, z, z);
}

DistanceQuery wall_at_x4() {
  return [](const Eigen::Vector3d& p, Eigen::Vector3d* g) {
    if (g) *g = Eigen::Vector3d::UnitX();
    return p.x() - 4.0;
  };
}

DistanceQuery sphere(const Eigen::Vector3d& c, double r) {
  return [c, r](const Eigen::Vector3d& p, Eigen::Vector3d* g) {
    const Eigen::Vector3d d = p - c;
    const double n = d.norm();
    if (g) *g = n > 1e-12 ? Eigen::Vector3d(d / n) : Eigen::Vector3d::UnitX();
    return n - r;
  };
}

struct Dense {
  double max_v = 0, max_a = 0, min_d = std::numeric_limits<double>::infinity();
};
Dense dense(const UniformBspline& s, const DistanceQuery& d = {}, int per_segment = 200) {
  Dense out;
  const int n = per_segment * s.num_segments();
  for (int k = 0; k <= n; ++k) {
    const double t = s.duration() * k / n;
    out.max_v = std::max(out.max_v, s.velocity(t).norm());
    out.max_a = std::max(out.max_a, s.acceleration(t).norm());
    if (d) out.min_d = std::min(out.min_d, d(s.position(t), nullptr));
  }
  return out;
}

void expect_state_eq(const BoundaryState& a, const BoundaryState& b, const char* when) {
  EXPECT_LT((a.position - b.position).norm(), 1e-9) << when;
  EXPECT_LT((a.velocity - b.velocity).norm(), 1e-9) << when;
  EXPECT_LT((a.acceleration - b.acceleration).norm(), 1e-8) << when;
}

BsplineOptimizerOptions only(double BsplineCostWeights::*term) {
  BsplineOptimizerOptions o;
  o.weights = {0, 0, 0, 0, 0};
  o.weights.*term = 1.0;
  return o;
}

}  // namespace

TEST(BsplineOptimizer, AnalyticGradientOfEachTermMatchesCentralDifferences) {
  // A fast path with a sharp corner near a sphere: every term is active.
  const UniformBspline s = fit_rest(l_path(2.6, 0.15), 0.15, Eigen::Vector3d(0, 1.0, 0), Eigen::Vector3d(0.5, 0, 0));
  const DistanceQuery field = sphere(Eigen::Vector3d(2.9, 2.3, 1.1), 0.3);
  const Eigen::Vector3d end_target(6.1, 2.05, 0.95);
  struct Case {
    const char* name;
    double BsplineCostWeights::*term;
    double BsplineCostTerms::*value;
  };
  const Case cases[] = {{"jerk", &BsplineCostWeights::jerk, &BsplineCostTerms::jerk},
                        {"velocity", &BsplineCostWeights::velocity, &BsplineCostTerms::velocity},
                        {"acceleration", &BsplineCostWeights::acceleration, &BsplineCostTerms::acceleration},
                        {"distance", &BsplineCostWeights::distance, &BsplineCostTerms::distance},
                        {"end_position", &BsplineCostWeights::end_position, &BsplineCostTerms::end_position}};
  for (const Case& c : cases) {
    BsplineOptimizerOptions o = only(c.term);
    o.end_mode = BsplineOptimizerOptions::EndMode::soft_position;
    o.samples_per_interval = 5;
    Eigen::MatrixX3d g;
    const Eigen::MatrixX3d q = s.control_points();
    const BsplineCostTerms terms = bspline_cost(q, s.interval(), field, o, end_target, &g);
    ASSERT_GT(terms.*(c.value), 1e-6) << c.name << " must be active for the check to mean something";
    EXPECT_DOUBLE_EQ(terms.total(), terms.*(c.value)) << c.name;
    ASSERT_EQ(g.rows(), q.rows());
    double worst = 0.0;
    const double h = 1e-6;
    for (Eigen::Index i = 0; i < q.rows(); ++i)
      for (int d = 0; d < 3; ++d) {
        Eigen::MatrixX3d qp = q, qm = q;
        qp(i, d) += h;
        qm(i, d) -= h;
        const double fd = (bspline_cost(qp, s.interval(), field, o, end_target).total() -
                           bspline_cost(qm, s.interval(), field, o, end_target).total()) /
                          (2 * h);
        worst = std::max(worst, std::abs(fd - g(i, d)) / (1.0 + std::abs(fd)));
      }
    EXPECT_LT(worst, 1e-5) << c.name;
    EXPECT_GT(g.norm(), 1e-6) << c.name;
  }
}

TEST(BsplineOptimizer, LowersJerkAndRemovesViolations) {
  // 1.6 m/s along the L: the fit turns the corner with far more than a_max.
  UniformBspline s = fit_rest(l_path(1.6, 0.15), 0.15);
  BsplineOptimizerOptions o;
  o.max_solver_time = 0.1;
  const Dense before = dense(s);
  ASSERT_GT(before.max_a, 1.5 * o.a_max);
  const BsplineOptimizerReport r = optimize_bspline(s, {}, o);
  EXPECT_GT(r.free_points, 10);
  EXPECT_GT(r.iterations, 0);
  EXPECT_LT(r.final_cost, r.initial_cost);
  EXPECT_LT(r.final.jerk, 0.5 * r.initial.jerk);
  EXPECT_LT(r.final.acceleration, 1e-2 * r.initial.acceleration);
  const Dense after = dense(s);
  // The hinges are soft: what is left is a small fraction of the limit (the feasibility pass removes it).
  EXPECT_LT(after.max_a, 1.1 * o.a_max);
  EXPECT_LT(after.max_v, 1.1 * o.v_max);
}

TEST(BsplineOptimizer, StartStateStaysExactThroughOptimizationAndFeasibilityPass) {
  const Eigen::Vector3d v0(0.3, 1.4, 0.1), a0(0.8, -0.6, 0.2);
  UniformBspline s = fit_rest(l_path(1.8, 0.15), 0.15, v0, a0);
  const BoundaryState start = s.start_state();
  EXPECT_LT((start.velocity - v0).norm(), 1e-12);
  BsplineOptimizerOptions o;
  o.max_solver_time = 0.1;
  const DistanceQuery ball = sphere(Eigen::Vector3d(2.9, 2.3, 1.0), 0.2);  // near the corner: the distance term acts
  const BsplineOptimizerReport r = optimize_bspline(s, ball, o);
  ASSERT_GT(r.initial.distance, 0.0);
  expect_state_eq(s.start_state(), start, "after optimisation");
  const FeasibilityResult f = enforce_feasibility(s, ball, o);
  expect_state_eq(s.start_state(), start, "after the feasibility pass");
  EXPECT_TRUE(f.feasible);
  EXPECT_FALSE(f.start_state_infeasible);
  const Dense d = dense(s);
  EXPECT_LE(d.max_v, o.v_max);
  EXPECT_LE(d.max_a, o.a_max);
}

TEST(BsplineOptimizer, FeasibilityPassEnforcesLimitsExactlyByReallocatingTime) {
  // 3 m/s with v_max = 2: no spline of this duration can be feasible. The L (flying in at
  // 1.2 m/s) with re-optimisation, and a straight line from rest with the re-fit alone.
  struct Case {
    const char* name;
    std::vector<Eigen::Vector3d> points;
    Eigen::Vector3d v0;
    bool reoptimize;
  };
  const Case cases[] = {{"L, re-optimised", l_path(3.0, 0.15), Eigen::Vector3d(0, 1.2, 0), true},
                        {"line, re-fit only", sample_polyline({{0, 0, 1}, {5.4, 0, 1}}, 3.0, 0.15), Eigen::Vector3d::Zero(), false}};
  for (const Case& c : cases) {
    UniformBspline s = fit_rest(c.points, 0.15, c.v0);
    BsplineOptimizerOptions o;
    o.max_solver_time = 0.1;
    optimize_bspline(s, {}, o);
    const BoundaryState start = s.start_state(), end = s.end_state();
    ASSERT_FALSE(is_feasible(s, o.v_max, o.a_max)) << c.name;
    FeasibilityOptions fo;
    fo.reoptimize = c.reoptimize;
    const FeasibilityResult f = enforce_feasibility(s, {}, o, fo);
    EXPECT_TRUE(f.feasible) << c.name;
    EXPECT_GT(f.reallocations, 0) << c.name;
    EXPECT_GT(f.duration, f.initial_duration) << c.name;
    EXPECT_NEAR(f.duration, s.duration(), 1e-12) << c.name;
    EXPECT_NEAR(s.interval(), 0.15, 0.15 / 4) << c.name << ": more knots, not a longer interval";
    // The result's maxima are exact and the limits hold on dense samples too.
    const Dense d = dense(s, {}, 400);
    EXPECT_LE(f.max_speed, o.v_max) << c.name;
    EXPECT_LE(f.max_acceleration, o.a_max) << c.name;
    EXPECT_LE(d.max_v, o.v_max) << c.name;
    EXPECT_LE(d.max_a, o.a_max) << c.name;
    EXPECT_NEAR(f.max_speed, d.max_v, 1e-3) << c.name;
    EXPECT_TRUE(is_feasible(s, o.v_max, o.a_max)) << c.name;
    expect_state_eq(s.start_state(), start, c.name);
    // The goal is kept, at rest.
    EXPECT_LT((s.end_state().position - end.position).norm(), 1e-9) << c.name;
    EXPECT_LT(s.end_state().velocity.norm(), 1e-9) << c.name;
  }
}

TEST(BsplineOptimizer, FeasibilityPassRefusesADegenerateSplineInsteadOfFittingThousandsOfKnots) {
  // Two points 2 mm apart fitted over 2 microseconds (what a front end whose path to a target
  // beside the start lasts microseconds once gave the planner): 1000 m/s. Re-timing it at its
  // own interval would take ~10^4 knots, a dense re-fit of gigabytes (an evaluation worker grew
  // to 10 GB); the pass stops at the knot limit and says infeasible.
  UniformBspline s = fit_rest({{1, 1, 1}, {1.002, 1, 1}}, 2e-6);
  BsplineOptimizerOptions o;
  FeasibilityOptions fo;
  fo.reoptimize = false;
  const FeasibilityResult f = enforce_feasibility(s, {}, o, fo);
  EXPECT_TRUE(f.knot_limit);
  EXPECT_FALSE(f.feasible);
  EXPECT_LT(s.num_segments(), 100);
}

TEST(BsplineOptimizer, FeasibilityPassStopsAtTheKnotLimit) {
  // With room for no more knots than the spline has (growth 1, + 64), slowing a 45 m line at
  // 3 m/s (300 knots) to 2 m/s would need about 450: the pass says so instead of fitting them.
  UniformBspline s = fit_rest(sample_polyline({{0, 0, 1}, {45, 0, 1}}, 3.0, 0.15), 0.15);
  BsplineOptimizerOptions o;
  FeasibilityOptions fo;
  fo.reoptimize = false;
  fo.max_knot_growth = 1.0;
  const FeasibilityResult f = enforce_feasibility(s, {}, o, fo);
  EXPECT_TRUE(f.knot_limit);
  EXPECT_FALSE(f.feasible);
  fo.max_knot_growth = 0.5;
  EXPECT_THROW(enforce_feasibility(s, {}, o, fo), Error);
}

TEST(BsplineOptimizer, FeasibilityPassLeavesFeasibleSplineAlone) {
  // Constant 0.8 m/s along a line: feasible as it is.
  const Eigen::Vector3d v(0.8, 0, 0), z = Eigen::Vector3d::Zero();
  UniformBspline s = UniformBspline::fit(sample_polyline({{0, 0, 1}, {3.2, 0, 1}}, 0.8, 0.2), 0.2, v, z, v, z);
  const Eigen::MatrixX3d q = s.control_points();
  BsplineOptimizerOptions o;
  ASSERT_TRUE(is_feasible(s, o.v_max, o.a_max));
  const FeasibilityResult f = enforce_feasibility(s, {}, o);
  EXPECT_TRUE(f.feasible);
  EXPECT_EQ(f.reallocations, 0);
  EXPECT_EQ(s.control_points(), q);
  EXPECT_NEAR(f.max_speed, 0.8, 1e-9);
}

TEST(BsplineOptimizer, FeasibilityFlagsInfeasibleStartState) {
  // The drone already flies at 3 m/s with v_max = 2: no spline from this state is feasible; the
  // pass says so and keeps the start (it does not pretend by changing it).
  const Eigen::Vector3d v0(3.0, 0, 0);
  UniformBspline s = fit_rest(sample_polyline({{0, 0, 1}, {4, 0, 1}}, 1.5, 0.15), 0.15, v0);
  BsplineOptimizerOptions o;
  const FeasibilityResult f = enforce_feasibility(s, {}, o);
  EXPECT_TRUE(f.start_state_infeasible);
  EXPECT_FALSE(f.feasible);
  EXPECT_GT(f.max_speed, o.v_max);
  EXPECT_LT((s.velocity(0) - v0).norm(), 1e-9);
}

TEST(BsplineOptimizer, WallIsPushedClearOfSafeDistance) {
  // d = x - 4: free space is x > 4. The front-end path runs along the wall at 0.3 m, inside
  // d_safe = 0.5; its (fixed) ends must stay there, the rest is pushed out.
  const UniformBspline initial = fit_rest(sample_polyline({{4.3, 0, 1}, {4.3, 5, 1}}, 1.5, 0.15), 0.15);
  const DistanceQuery wall = wall_at_x4();
  BsplineOptimizerOptions o;
  o.max_solver_time = 0.1;
  auto middle_clearance = [&](const UniformBspline& s) {
    double m = std::numeric_limits<double>::infinity();
    for (double t = 0.3 * s.duration(); t <= 0.7 * s.duration(); t += 0.01) m = std::min(m, wall(s.position(t), nullptr));
    return m;
  };
  UniformBspline without = initial;
  optimize_bspline(without, {}, o);
  EXPECT_LT(middle_clearance(without), 0.31);  // nothing else moves it
  UniformBspline s = initial;
  const BsplineOptimizerReport r = optimize_bspline(s, wall, o);
  EXPECT_LT(r.final.distance, 0.5 * r.initial.distance);
  EXPECT_GE(middle_clearance(s), o.safe_distance - 0.02);
  EXPECT_GE(dense(s, wall).min_d, 0.3 - 1e-9);  // never closer than the fixed ends
  // The feasibility pass (re-optimising with the field) keeps it clear.
  const FeasibilityResult f = enforce_feasibility(s, wall, o);
  EXPECT_TRUE(f.feasible);
  EXPECT_GE(middle_clearance(s), o.safe_distance - 0.02);
}

TEST(BsplineOptimizer, SphereObstacleIsAvoided) {
  // A straight 5 m line through a 0.4 m sphere (centre slightly off the line).
  UniformBspline s = fit_rest(sample_polyline({{0, 0, 1}, {5, 0, 1}}, 1.5, 0.15), 0.15);
  const DistanceQuery ball = sphere(Eigen::Vector3d(2.5, 0.05, 1.0), 0.4);
  BsplineOptimizerOptions o;
  o.max_solver_time = 0.1;
  ASSERT_LT(dense(s, ball).min_d, 0.0);
  optimize_bspline(s, ball, o);
  EXPECT_GE(dense(s, ball).min_d, o.safe_distance - 0.03);
}

TEST(BsplineOptimizer, SoftEndMovesTheEndOnlySlightly) {
  UniformBspline fixed = fit_rest(l_path(1.6, 0.15), 0.15);
  UniformBspline soft = fixed;
  BsplineOptimizerOptions o;
  o.max_solver_time = 0.1;
  const BsplineOptimizerReport rf = optimize_bspline(fixed, {}, o);
  o.end_mode = BsplineOptimizerOptions::EndMode::soft_position;
  const BsplineOptimizerReport rs = optimize_bspline(soft, {}, o);
  EXPECT_EQ(rs.free_points, rf.free_points + 3);
  EXPECT_LT(rs.final_cost, rf.final_cost);
  EXPECT_LT((soft.end_state().position - Eigen::Vector3d(6, 2, 1)).norm(), 0.1);
  EXPECT_LT((fixed.end_state().position - Eigen::Vector3d(6, 2, 1)).norm(), 1e-9);
}

TEST(BsplineOptimizer, SolverLimitsAreHonoured) {
  UniformBspline s = fit_rest(l_path(1.6, 0.15), 0.15);
  BsplineOptimizerOptions o;
  o.max_iterations = 3;
  o.max_solver_time = 10.0;
  const BsplineOptimizerReport r = optimize_bspline(s, {}, o);
  EXPECT_LE(r.iterations, 4);  // Ceres counts the initial state as iteration 0
  EXPECT_FALSE(r.converged);
  o.max_iterations = 100000;
  o.max_solver_time = 2e-4;
  UniformBspline s2 = fit_rest(l_path(1.6, 0.05), 0.05);  // ~100 segments
  const BsplineOptimizerReport r2 = optimize_bspline(s2, sphere(Eigen::Vector3d(2.5, 1.8, 1), 0.3), o);
  EXPECT_LT(r2.solver_seconds, 0.02);
  // A spline without free control points is returned as is.
  UniformBspline tiny = fit_rest({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0, 0)}, 0.1);
  const Eigen::MatrixX3d q = tiny.control_points();
  EXPECT_EQ(optimize_bspline(tiny, {}, BsplineOptimizerOptions{}).free_points, 0);
  EXPECT_EQ(tiny.control_points(), q);
}

TEST(BsplineOptimizer, InvalidOptionsThrow) {
  UniformBspline s = fit_rest(l_path(1.0, 0.2), 0.2);
  auto with = [](auto&& edit) {
    BsplineOptimizerOptions o;
    edit(o);
    return o;
  };
  EXPECT_THROW(optimize_bspline(s, {}, with([](auto& o) { o.v_max = 0; })), Error);
  EXPECT_THROW(optimize_bspline(s, {}, with([](auto& o) { o.a_max = -1; })), Error);
  EXPECT_THROW(optimize_bspline(s, {}, with([](auto& o) { o.samples_per_interval = 0; })), Error);
  EXPECT_THROW(optimize_bspline(s, {}, with([](auto& o) { o.weights.distance = -1; })), Error);
  EXPECT_THROW(optimize_bspline(s, {}, with([](auto& o) { o.weights.jerk = std::nan(""); })), Error);
  EXPECT_THROW(bspline_cost(Eigen::MatrixX3d::Zero(3, 3), 0.1, {}, {}, Eigen::Vector3d::Zero()), Error);
  EXPECT_THROW(enforce_feasibility(s, {}, with([](auto& o) { o.v_max = 0; })), Error);
  FeasibilityOptions fo;
  fo.margin = 0.7;
  EXPECT_THROW(enforce_feasibility(s, {}, {}, fo), Error);
  UniformBspline empty;
  EXPECT_THROW(optimize_bspline(empty, {}, {}), Error);
}

TEST(BsplineOptimizerYaw, RespectsRateAndWrapsTheShortWay) {
  const double deg = kPi / 180;
  // 170 deg -> -170 deg is a 20 deg turn through 180, not 340 deg back.
  const YawProfile y = plan_yaw(170 * deg, -170 * deg, 2.0, 0.5, 0.1);
  EXPECT_NEAR(y.duration(), 2.0, 1e-12);
  EXPECT_LE(y.interval, 0.1 + 1e-12);
  EXPECT_NEAR(y.yaw.front(), 170 * deg, 1e-12);
  EXPECT_NEAR(y.yaw.back(), -170 * deg, 1e-12);
  double total = 0;
  for (size_t k = 0; k + 1 < y.yaw.size(); ++k) {
    const double step = wrap_angle(y.yaw[k + 1] - y.yaw[k]);
    EXPECT_GT(step, 0.0);
    EXPECT_LE(std::abs(step) / y.interval, 0.5 + 1e-9);
    EXPECT_LE(std::abs(y.yaw[k]), kPi);
    total += step;
  }
  EXPECT_NEAR(total, 20 * deg, 1e-9);
  // Through the wrap: at the midpoint it points at +-180.
  EXPECT_NEAR(std::abs(y.at(1.0)), kPi, 1e-9);
}

TEST(BsplineOptimizerYaw, ExtendsDurationWhenTheTurnNeedsLonger) {
  const YawProfile y = plan_yaw(0.0, kPi / 2, 1.0, 0.5, 0.1);  // needs pi s at 0.5 rad/s
  EXPECT_NEAR(y.duration(), kPi, 1e-9);
  for (size_t k = 0; k + 1 < y.yaw.size(); ++k) EXPECT_LE(std::abs(wrap_angle(y.yaw[k + 1] - y.yaw[k])) / y.interval, 0.5 + 1e-9);
  EXPECT_NEAR(y.yaw.back(), kPi / 2, 1e-12);
  // Negative turn, inputs outside (-pi, pi].
  const YawProfile n = plan_yaw(4 * kPi + 0.3, -0.3, 0.5, 1.0, 0.05);
  EXPECT_NEAR(n.duration(), 0.6, 1e-9);
  EXPECT_NEAR(n.yaw.front(), 0.3, 1e-12);
  EXPECT_NEAR(n.yaw.back(), -0.3, 1e-12);
  EXPECT_NEAR(n.at(0.3), 0.0, 1e-9);
  // No turn: the trajectory's duration, constant yaw.
  const YawProfile c = plan_yaw(1.0, 1.0, 3.0, 1.0, 0.1);
  EXPECT_NEAR(c.duration(), 3.0, 1e-9);
  for (double v : c.yaw) EXPECT_NEAR(v, 1.0, 1e-12);
  EXPECT_NEAR(wrap_angle(kPi), kPi, 1e-15);
  EXPECT_NEAR(wrap_angle(-kPi), kPi, 1e-15);
  EXPECT_NEAR(wrap_angle(3 * kPi / 2), -kPi / 2, 1e-12);
}

TEST(BsplineOptimizerYaw, AlongLooksWhereTheDroneFliesAndFacesTheTargetAtTheEnd) {
  // 4 s flying along +y at 1 m/s, starting with the camera at yaw 0 and asked to end at pi.
  // (The look-ahead shortens near the end: the last second looks less far, 0.5 m at 3.5 s.)
  const double rate = kPi / 2;
  const auto along_y = [](double t) { return Eigen::Vector3d(0, std::min(t, 4.0), 0); };
  const YawProfile y = plan_yaw_along(0.0, kPi, 4.0, along_y, rate, 0.05, 0.5);
  EXPECT_NEAR(y.yaw.front(), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(y.yaw.back()), kPi, 1e-12);
  for (size_t k = 0; k + 1 < y.yaw.size(); ++k)
    ASSERT_LE(std::abs(wrap_angle(y.yaw[k + 1] - y.yaw[k])) / y.interval, rate + 1e-9) << k;
  // Turned to the direction of travel (+y) within a second, and still looking along it at 2 s.
  EXPECT_NEAR(y.at(1.0), kPi / 2, 1e-9);
  EXPECT_NEAR(y.at(2.0), kPi / 2, 1e-9);
  // The last quarter turn to pi fits in the flight: it begins about 1 s before the end.
  EXPECT_NEAR(y.at(2.9), kPi / 2, 1e-9);
  EXPECT_NEAR(y.duration(), 4.0, 0.06);
  // Slower than min_speed: straight to the target, as plan_yaw(duration 0) would.
  const YawProfile slow = plan_yaw_along(0.0, kPi / 2, 2.0, [](double t) { return Eigen::Vector3d(0.1 * t, 0, 0); }, rate, 0.05, 0.5);
  EXPECT_NEAR(slow.at(1.0), kPi / 2, 1e-9);
  // A turn longer than the flight: the profile goes on past it (the drone hovers) until it is done.
  const YawProfile hover = plan_yaw_along(0.0, kPi, 0.5, along_y, rate, 0.05, 0.5);
  EXPECT_NEAR(hover.duration(), 2.0, 0.06);
  EXPECT_NEAR(std::abs(hover.yaw.back()), kPi, 1e-12);
  EXPECT_THROW(plan_yaw_along(0, 1, 1, along_y, rate, 0.05, -1.0), Error);
  EXPECT_THROW(plan_yaw_along(0, 1, 1, along_y, rate, 0.05, 0.5, 0.0), Error);
}

TEST(BsplineOptimizerYaw, InvalidInputThrows) {
  EXPECT_THROW(plan_yaw(0, 1, 1, 0.0, 0.1), Error);
  EXPECT_THROW(plan_yaw(0, 1, 1, 1.0, 0.0), Error);
  EXPECT_THROW(plan_yaw(0, 1, -1, 1.0, 0.1), Error);
  EXPECT_THROW(plan_yaw(std::nan(""), 1, 1, 1.0, 0.1), Error);
  EXPECT_THROW(YawProfile{}.at(0.0), Error);
}

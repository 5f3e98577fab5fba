// Uniform cubic B-splines (the trajectory representation of Sec. V.B / Eq. 5 of "Flying to
// Image-Specified Objects: 3D Quadrotor Navigation via Cross-Graph Memory and Viewpoint
// Planning", as in FUEL): basis evaluation, derivatives, derivative control points and their
// convex-hull bound, the exact maxima, the constrained fit and the errors.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "qnav/error.hpp"
#include "qnav/trajectory/uniform_bspline.hpp"

using namespace qnav;

namespace {

Eigen::MatrixX3d random_points(int n, unsigned seed, double scale = 1.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::MatrixX3d q(n, 3);
  for (int i = 0; i < n; ++i) q.row(i) << u(rng) + 0.3 * i, u(rng), u(rng);
  return q;
}

void expect_vec_near(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol, const char* what) {
  EXPECT_LT((a - b).norm(), tol) << what << ": (" << a.transpose() << ") vs (" << b.transpose() << ")";
}

}  // namespace

TEST(UniformBspline, BasisMatchesHandComputedValues) {
  // x: 0 1 3 2 5, y = 2x, z = 1; interval 0.5 s.
  Eigen::MatrixX3d q(5, 3);
  const double x[5] = {0, 1, 3, 2, 5};
  for (int i = 0; i < 5; ++i) q.row(i) << x[i], 2 * x[i], 1.0;
  const UniformBspline s(q, 0.5);
  EXPECT_DOUBLE_EQ(s.duration(), 1.0);
  // t = 0: (q0 + 4 q1 + q2) / 6 = 7/6; v = (q2 - q0) / (2 ts) = 3; a = (q0 - 2 q1 + q2) / ts^2 = 4.
  expect_vec_near(s.position(0.0), Eigen::Vector3d(7.0 / 6, 14.0 / 6, 1.0), 1e-12, "p(0)");
  expect_vec_near(s.velocity(0.0), Eigen::Vector3d(3, 6, 0), 1e-12, "v(0)");
  expect_vec_near(s.acceleration(0.0), Eigen::Vector3d(4, 8, 0), 1e-12, "a(0)");
  // t = 0.25 (s = 1/2): basis weights (1, 23, 23, 1) / 48 -> (0 + 23 + 69 + 2) / 48.
  expect_vec_near(s.position(0.25), Eigen::Vector3d(94.0 / 48, 188.0 / 48, 1.0), 1e-12, "p(0.25)");
  // Jerk on segment 0: (-q0 + 3 q1 - 3 q2 + q3) / ts^3 = -4 / 0.125.
  expect_vec_near(s.jerk(0.1), Eigen::Vector3d(-32, -64, 0), 1e-9, "j(0.1)");
  // Knot 1 (t = 0.5), evaluated on segment 1: (q1 + 4 q2 + q3) / 6 = 15 / 6.
  expect_vec_near(s.position(0.5), Eigen::Vector3d(2.5, 5.0, 1.0), 1e-12, "p(0.5)");
  // End (t = 1): (q2 + 4 q3 + q4) / 6 = 16 / 6; clamped beyond.
  expect_vec_near(s.position(1.0), Eigen::Vector3d(16.0 / 6, 32.0 / 6, 1.0), 1e-12, "p(1)");
  expect_vec_near(s.position(7.0), s.position(1.0), 1e-15, "clamped");
  expect_vec_near(s.position(-1.0), s.position(0.0), 1e-15, "clamped");
}

TEST(UniformBspline, DerivativesMatchFiniteDifferences) {
  const UniformBspline s(random_points(9, 3), 0.2);
  const double h = 1e-5;
  for (double t = 0.013; t < s.duration() - 0.01; t += 0.0371) {
    const Eigen::Vector3d v_fd = (s.position(t + h) - s.position(t - h)) / (2 * h);
    const Eigen::Vector3d a_fd = (s.velocity(t + h) - s.velocity(t - h)) / (2 * h);
    expect_vec_near(s.velocity(t), v_fd, 1e-6 * (1 + v_fd.norm()), "velocity");
    expect_vec_near(s.acceleration(t), a_fd, 1e-5 * (1 + a_fd.norm()), "acceleration");
    // Jerk is piecewise constant: compare away from knots.
    const double frac = t / s.interval() - std::floor(t / s.interval());
    if (frac > 0.01 && frac < 0.99) {
      const Eigen::Vector3d j_fd = (s.acceleration(t + h) - s.acceleration(t - h)) / (2 * h);
      expect_vec_near(s.jerk(t), j_fd, 1e-4 * (1 + j_fd.norm()), "jerk");
    }
  }
  // C2 at the knots: position, velocity and acceleration continuous across t = k ts.
  for (int k = 1; k < s.num_segments(); ++k) {
    const double t = k * s.interval(), e = 1e-9;
    expect_vec_near(s.acceleration(t - e), s.acceleration(t + e), 1e-5, "C2 at knot");
  }
}

TEST(UniformBspline, DerivativeControlPointsGiveKnotValues) {
  const UniformBspline s(random_points(8, 5), 0.3);
  const Eigen::MatrixX3d v = s.velocity_points(), a = s.acceleration_points();
  ASSERT_EQ(v.rows(), 7);
  ASSERT_EQ(a.rows(), 6);
  for (int k = 0; k <= s.num_segments(); ++k) {
    const double t = k * s.interval();
    // Quadratic B-spline of the velocity points at knot k: (v_k + v_k+1) / 2; linear in the acceleration points.
    expect_vec_near(s.velocity(t), 0.5 * (v.row(k) + v.row(k + 1)).transpose(), 1e-9, "v at knot");
    expect_vec_near(s.acceleration(t), a.row(k).transpose(), 1e-9, "a at knot");
  }
}

TEST(UniformBspline, ConvexHullBoundsDenseMaximumAndExactMaximumMatchesIt) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const UniformBspline s(random_points(10, seed, 0.8), 0.25);
    double dense_v = 0, dense_a = 0;
    const int per_segment = 600;  // includes every knot
    for (int k = 0; k <= per_segment * s.num_segments(); ++k) {
      const double t = s.interval() * k / per_segment;
      dense_v = std::max(dense_v, s.velocity(t).norm());
      dense_a = std::max(dense_a, s.acceleration(t).norm());
    }
    EXPECT_GE(s.velocity_hull_bound(), dense_v - 1e-12) << "seed " << seed;
    EXPECT_GE(s.acceleration_hull_bound(), dense_a - 1e-12) << "seed " << seed;
    // The exact maximum is never below a sample, never above the hull, and the dense samples
    // (spacing 0.0004 s) come within a hair of it.
    EXPECT_GE(s.max_speed(), dense_v - 1e-12) << "seed " << seed;
    EXPECT_LE(s.max_speed(), s.velocity_hull_bound() + 1e-12) << "seed " << seed;
    EXPECT_NEAR(s.max_speed(), dense_v, 1e-3 * (1 + dense_v)) << "seed " << seed;
    EXPECT_NEAR(s.max_acceleration(), dense_a, 1e-9 * (1 + dense_a)) << "seed " << seed;
  }
}

TEST(UniformBspline, MaxSpeedFindsInteriorPeak) {
  // Velocity points 1, 3, 1 along x (q = 0, 1, 4, 5 at ts = 1): v(s) = 2 + 2 s - 2 s^2, equal to 2
  // at both knots and peaking at 2.5 at s = 1/2, below the hull bound 3.
  Eigen::MatrixX3d q = Eigen::MatrixX3d::Zero(4, 3);
  q.col(0) << 0, 1, 4, 5;
  const UniformBspline s(q, 1.0);
  EXPECT_NEAR(s.velocity(0.0).norm(), 2.0, 1e-12);
  EXPECT_NEAR(s.velocity(0.5).norm(), 2.5, 1e-12);
  EXPECT_NEAR(s.max_speed(), 2.5, 1e-12);
  EXPECT_NEAR(s.velocity_hull_bound(), 3.0, 1e-12);
}

TEST(UniformBspline, FitPassesNearPointsWithExactBoundaryState) {
  // Points on a helix sampled every 0.1 s, with its true boundary derivatives.
  const double ts = 0.1, w = 1.2, r = 1.5;
  auto p = [&](double t) { return Eigen::Vector3d(r * std::cos(w * t), r * std::sin(w * t), 0.3 * t); };
  auto v = [&](double t) { return Eigen::Vector3d(-r * w * std::sin(w * t), r * w * std::cos(w * t), 0.3); };
  auto a = [&](double t) { return Eigen::Vector3d(-r * w * w * std::cos(w * t), -r * w * w * std::sin(w * t), 0.0); };
  std::vector<Eigen::Vector3d> pts;
  const int K = 31;
  for (int k = 0; k < K; ++k) pts.push_back(p(k * ts));
  const double T = (K - 1) * ts;
  const UniformBspline s = UniformBspline::fit(pts, ts, v(0), a(0), v(T), a(T));
  EXPECT_EQ(s.control_points().rows(), K + 2);
  EXPECT_DOUBLE_EQ(s.interval(), ts);
  EXPECT_NEAR(s.duration(), T, 1e-12);
  for (int k = 0; k < K; ++k) expect_vec_near(s.position(k * ts), pts[static_cast<size_t>(k)], 2e-3, "fit at sample");
  expect_vec_near(s.position(0), p(0), 1e-12, "start p");
  expect_vec_near(s.velocity(0), v(0), 1e-12, "start v");
  expect_vec_near(s.acceleration(0), a(0), 1e-11, "start a");
  expect_vec_near(s.position(T), p(T), 1e-12, "end p");
  expect_vec_near(s.velocity(T), v(T), 1e-12, "end v");
  expect_vec_near(s.acceleration(T), a(T), 1e-11, "end a");
  // Between samples it follows the curve too.
  for (double t = 0.05; t < T; t += 0.1) expect_vec_near(s.position(t), p(t), 3e-3, "fit between samples");
}

TEST(UniformBspline, FitWithTwoOrThreePointsSubdividesAndKeepsBoundaryExact) {
  const Eigen::Vector3d v0(0.5, 0, 0), a0(0, 0.2, 0), v1(0.1, 0.1, 0), a1(0, 0, 0);
  for (int n : {2, 3}) {
    std::vector<Eigen::Vector3d> pts;
    for (int k = 0; k < n; ++k) pts.emplace_back(0.1 * k, 0.05 * k, 1.0);
    const UniformBspline s = UniformBspline::fit(pts, 0.2, v0, a0, v1, a1);
    EXPECT_NEAR(s.duration(), 0.2 * (n - 1), 1e-12) << n << " points";
    EXPECT_NEAR(s.interval(), n == 2 ? 0.2 / 3 : 0.1, 1e-12);
    expect_vec_near(s.position(0), pts.front(), 1e-12, "start p");
    expect_vec_near(s.velocity(0), v0, 1e-12, "start v");
    expect_vec_near(s.acceleration(0), a0, 1e-10, "start a");
    expect_vec_near(s.position(s.duration()), pts.back(), 1e-12, "end p");
    expect_vec_near(s.velocity(s.duration()), v1, 1e-12, "end v");
    expect_vec_near(s.acceleration(s.duration()), a1, 1e-10, "end a");
  }
}

TEST(UniformBspline, BoundaryControlPointsRoundTrip) {
  BoundaryState st{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(-0.5, 0.4, 0.1), Eigen::Vector3d(0.3, -0.2, 0.7)};
  Eigen::MatrixX3d q(6, 3);
  q.topRows<3>() = UniformBspline::boundary_control_points(st, 0.15);
  q.bottomRows<3>() = UniformBspline::boundary_control_points(st, 0.15);  // the same rows give the end state
  const UniformBspline s(q, 0.15);
  for (const BoundaryState& got : {s.start_state(), s.end_state()}) {
    expect_vec_near(got.position, st.position, 1e-12, "p");
    expect_vec_near(got.velocity, st.velocity, 1e-12, "v");
    expect_vec_near(got.acceleration, st.acceleration, 1e-11, "a");
  }
}

TEST(UniformBspline, ErrorsNameTheValue) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto message = [](auto&& f) -> std::string {
    try {
      f();
    } catch (const Error& e) {
      return e.what();
    }
    return "<no error>";
  };
  EXPECT_NE(message([] { UniformBspline(Eigen::MatrixX3d::Zero(3, 3), 0.1); }).find("got 3"), std::string::npos);
  EXPECT_NE(message([] { UniformBspline(Eigen::MatrixX3d::Zero(4, 3), 0.0); }).find("got 0"), std::string::npos);
  EXPECT_NE(message([] { UniformBspline(Eigen::MatrixX3d::Zero(4, 3), -0.5); }).find("-0.5"), std::string::npos);
  EXPECT_NE(message([&] { UniformBspline(Eigen::MatrixX3d::Zero(4, 3), nan); }).find("interval"), std::string::npos);
  Eigen::MatrixX3d bad = Eigen::MatrixX3d::Zero(5, 3);
  bad(2, 1) = nan;
  EXPECT_NE(message([&] { UniformBspline(bad, 0.1); }).find("control point 2"), std::string::npos);

  const Eigen::Vector3d z = Eigen::Vector3d::Zero();
  EXPECT_NE(message([&] { UniformBspline::fit({z}, 0.1, z, z, z, z); }).find("got 1"), std::string::npos);
  EXPECT_NE(message([&] { UniformBspline::fit({}, 0.1, z, z, z, z); }).find("got 0"), std::string::npos);
  EXPECT_NE(message([&] { UniformBspline::fit({z, z}, 0.0, z, z, z, z); }).find("interval"), std::string::npos);
  EXPECT_NE(message([&] { UniformBspline::fit({z, Eigen::Vector3d(nan, 0, 0), z}, 0.1, z, z, z, z); }).find("point 1"),
            std::string::npos);
  EXPECT_NE(message([&] { UniformBspline::fit({z, z}, 0.1, Eigen::Vector3d(0, nan, 0), z, z, z); }).find("start_v"),
            std::string::npos);
  EXPECT_NE(message([&] { UniformBspline::fit({z, z}, 0.1, z, z, z, Eigen::Vector3d::Constant(INFINITY)); }).find("end_a"),
            std::string::npos);
  EXPECT_THROW(UniformBspline().position(0.0), Error);
  EXPECT_THROW(UniformBspline(Eigen::MatrixX3d::Zero(5, 3), 0.1).max_speed_on_segment(2), Error);
}

// Time parametrisation of a geometric path (qnav/planning/time_parametrization.hpp): with
// limit_corner_acceleration (bspline's last fallback) every sampled reference stays within
// v_max and a_max, corners included; without it a 90-degree corner asks for more than a_max
// (what astar_follower's references do, left to the vehicle's clamp).
#include "qnav/planning/time_parametrization.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace qnav {
namespace {

struct Extremes {
  double speed = 0.0, acceleration = 0.0;
};

Extremes extremes(const Trajectory& t) {
  Extremes e;
  for (const auto& s : t.samples) {
    e.speed = std::max(e.speed, s.velocity.norm());
    e.acceleration = std::max(e.acceleration, s.acceleration.norm());
  }
  return e;
}

TEST(TimeParametrization, ACornerAsksForMoreThanAMaxUnlessLimited) {
  const std::vector<Eigen::Vector3d> corner = {{0, 0, 1}, {2, 0, 1}, {2, 2, 1}};
  TimeParametrizationOptions o;
  const Extremes loose = extremes(time_parametrize(corner, 0.0, 0.0, o));
  EXPECT_GT(loose.acceleration, 1.5 * o.a_max);
  o.limit_corner_acceleration = true;
  const Trajectory t = time_parametrize(corner, 0.0, 0.0, o);
  const Extremes limited = extremes(t);
  EXPECT_LE(limited.acceleration, o.a_max + 1e-9);
  EXPECT_LE(limited.speed, o.v_max + 1e-9);
  // It still goes from the start to the end of the path, at rest at both ends.
  EXPECT_EQ(t.samples.front().position, corner.front());
  EXPECT_LT((t.samples.back().position - corner.back()).norm(), 1e-12);
  EXPECT_LT(t.samples.back().velocity.norm(), 1e-12);
  EXPECT_GT(t.samples.back().t, 0.0);
}

TEST(TimeParametrization, LimitedReferencesStayWithinTheLimitsOnRandomPaths) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> step(0.05, 1.5), angle(-M_PI, M_PI), climb(-0.3, 0.3);
  TimeParametrizationOptions o;
  o.limit_corner_acceleration = true;
  double worst = 0.0;
  for (int path = 0; path < 200; ++path) {
    std::vector<Eigen::Vector3d> p = {{0, 0, 1}};
    const int n = 2 + path % 9;
    for (int k = 0; k < n; ++k) {
      // Lattice turns (45 and 90 degrees, reversals) and arbitrary ones, short and long legs.
      const double a = path % 2 ? std::round(angle(rng) / (M_PI / 4)) * (M_PI / 4) : angle(rng);
      const double l = step(rng);
      p.push_back(p.back() + Eigen::Vector3d(l * std::cos(a), l * std::sin(a), l * climb(rng)));
    }
    const Extremes e = extremes(time_parametrize(p, 0.0, 1.0, o));
    ASSERT_LE(e.speed, o.v_max + 1e-9) << "path " << path;
    ASSERT_LE(e.acceleration, o.a_max + 1e-9) << "path " << path;
    worst = std::max(worst, e.acceleration);
  }
  EXPECT_GT(worst, 0.5 * o.a_max);  // the limit is used, not avoided by crawling
}

}  // namespace
}  // namespace qnav

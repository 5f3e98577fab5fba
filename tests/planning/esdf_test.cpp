// The ESDF of the trajectory optimisation: exact against brute force, its sign convention, the
// cap, unknown space, the interpolated value and gradient, the window's edges and bad windows.
#include "qnav/trajectory/esdf.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "planning/planning_maps.hpp"
#include "qnav/error.hpp"
#include "qnav/mapping/voxel_traversal.hpp"

namespace qnav {
namespace {

using test::TestGrid;

constexpr double kFloatTol = 2e-6;  // values are stored as float

// The key of cell c of the ESDF's grid.
Eigen::Vector3i key_of(const Esdf& e, const Eigen::Vector3i& c) {
  return voxel_key(e.grid().center(c), e.grid().resolution);
}

// Brute force: for every window voxel, the centre distance to the nearest voxel of the other
// kind (obstacle for the rest, non-obstacle for obstacles) among the window voxels, capped.
std::vector<double> brute_force(const OccupancyMap& map, const GridShape& grid, const EsdfOptions& o) {
  std::vector<Eigen::Vector3d> centers;
  std::vector<bool> obstacle;
  for (size_t i = 0; i < grid.size(); ++i) {
    const Eigen::Vector3d c = grid.center(grid.cell(i));
    const VoxelState s = map.voxel_state(voxel_key(c, grid.resolution));
    centers.push_back(c);
    obstacle.push_back(s == VoxelState::occupied || (o.unknown_is_occupied && s == VoxelState::unknown));
  }
  std::vector<double> out(grid.size());
  for (size_t i = 0; i < grid.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < grid.size(); ++j)
      if (obstacle[j] != obstacle[i]) best = std::min(best, (centers[i] - centers[j]).norm());
    best = std::min(best, o.max_distance);
    out[i] = obstacle[i] ? -best : best;
  }
  return out;
}

Eigen::AlignedBox3d box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) { return Eigen::AlignedBox3d(lo, hi); }

TEST(EsdfExact, MatchesBruteForceOnRandomMapsAtVoxelCentres) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int trial = 0; trial < 24; ++trial) {
    const double res = trial % 3 == 0 ? 0.25 : 0.1;
    TestGrid g(res);
    // A random map larger than the window (its obstacles outside must not count), keys on both
    // sides of zero.
    const Eigen::Vector3i lo(-6 + trial % 4, -4, -3 - trial % 2);
    Eigen::Vector3i dims(2 + static_cast<int>(u01(rng) * 11), 2 + static_cast<int>(u01(rng) * 9),
                         1 + static_cast<int>(u01(rng) * 7));
    if (trial == 5) dims = Eigen::Vector3i(13, 1, 1);  // single lines and flat slabs
    if (trial == 6) dims = Eigen::Vector3i(1, 9, 6);
    const double p_occupied = 0.03 + 0.3 * u01(rng), p_unknown = 0.2 * u01(rng);
    for (int z = lo.z() - 2; z < lo.z() + dims.z() + 2; ++z)
      for (int y = lo.y() - 2; y < lo.y() + dims.y() + 2; ++y)
        for (int x = lo.x() - 2; x < lo.x() + dims.x() + 2; ++x) {
          const double r = u01(rng);
          const Eigen::Vector3d c = voxel_center({x, y, z}, res);
          if (r < p_occupied) g.set(c, c, VoxelState::occupied);
          else if (r >= p_occupied + p_unknown) g.set(c, c, VoxelState::free);
        }
    // A window that is not on voxel faces: grown to whole voxels.
    const double f0 = 0.02 + 0.43 * u01(rng), f1 = 0.55 + 0.43 * u01(rng);
    const Eigen::Vector3d wlo = (lo.cast<double>().array() + f0).matrix() * res;
    const Eigen::Vector3d whi = ((lo + dims).cast<double>().array() - 1.0 + f1).matrix() * res;
    for (bool unknown_is_occupied : {false, true}) {
      EsdfOptions o;
      o.unknown_is_occupied = unknown_is_occupied;
      o.max_distance = trial % 4 == 1 ? 0.35 : 10.0;
      Esdf esdf;
      esdf.compute(g, box(wlo, whi), o);
      ASSERT_EQ(esdf.grid().dims, dims) << "trial " << trial;
      EXPECT_TRUE(esdf.grid().origin.isApprox(lo.cast<double>() * res, 1e-12));
      EXPECT_EQ(key_of(esdf, Eigen::Vector3i::Zero()), lo);
      const std::vector<double> expected = brute_force(g, esdf.grid(), o);
      for (size_t i = 0; i < expected.size(); ++i) {
        const Eigen::Vector3i c = esdf.grid().cell(i);
        ASSERT_NEAR(esdf.voxel_distance(c), expected[i], kFloatTol)
            << "trial " << trial << " cell " << c.transpose() << " unknown_is_occupied " << unknown_is_occupied;
        ASSERT_NEAR(esdf.distance(esdf.grid().center(c)), expected[i], kFloatTol);
      }
    }
  }
}

// Thick obstacles, one cut by the window's border (its nearest free voxels outside the window
// do not count), with caps above and below their depth, and with unknown space as obstacles.
TEST(EsdfExact, ThickObstaclesCutByTheWindowMatchBruteForce) {
  TestGrid g(0.1);
  g.set(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(2.0, 3, 2), VoxelState::free);  // unknown beyond x = 2
  g.set(Eigen::Vector3d(-0.3, 0.5, 0.2), Eigen::Vector3d(0.3, 1.1, 0.8), VoxelState::occupied);
  g.set(Eigen::Vector3d(1.2, 1.2, 0.3), Eigen::Vector3d(1.7, 1.7, 0.8), VoxelState::occupied);
  for (double cap : {5.0, 0.15}) {
    for (bool unknown_is_occupied : {false, true}) {
      EsdfOptions o;
      o.max_distance = cap;
      o.unknown_is_occupied = unknown_is_occupied;
      Esdf esdf;
      esdf.compute(g, box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2.4, 2.4, 1.2)), o);
      const std::vector<double> expected = brute_force(g, esdf.grid(), o);
      for (size_t i = 0; i < expected.size(); ++i)
        ASSERT_NEAR(esdf.voxel_distance(esdf.grid().cell(i)), expected[i], kFloatTol)
            << "cell " << esdf.grid().cell(i).transpose() << " cap " << cap << " unknown " << unknown_is_occupied;
    }
  }
  // The cut obstacle at the border: three voxels deep along x from there, no free voxel beyond.
  Esdf esdf;
  EsdfOptions o;
  o.max_distance = 5.0;
  esdf.compute(g, box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2.4, 2.4, 1.2)), o);
  EXPECT_NEAR(esdf.distance(Eigen::Vector3d(0.05, 0.85, 0.55)), -0.3, kFloatTol);
}

TEST(EsdfExact, WindowIsGrownToWholeVoxels) {
  TestGrid g(0.1);
  test::free_room(g, Eigen::Vector3d(2, 2, 2));
  Esdf esdf;
  esdf.compute(g, box(Eigen::Vector3d(0.05, 0.3, -0.25), Eigen::Vector3d(0.95, 0.6, 0.25)));
  EXPECT_EQ(esdf.grid().dims, Eigen::Vector3i(10, 3, 6));
  EXPECT_TRUE(esdf.grid().origin.isApprox(Eigen::Vector3d(0.0, 0.3, -0.3), 1e-12));
  EXPECT_TRUE(esdf.bounds().max().isApprox(Eigen::Vector3d(1.0, 0.6, 0.3), 1e-12));
}

TEST(EsdfSign, NegativeInsideAThickObstacleAndZeroOnItsFace) {
  TestGrid g(0.1);
  test::cluttered_room(g);
  // A 1 m cube of obstacle, centres 2.05 .. 2.95 in x and y, 0.55 .. 1.45 in z, well away from
  // the pillars (the nearest at y = 1.0 + 0.2).
  g.set(Eigen::Vector3d(2.0, 2.0, 0.5), Eigen::Vector3d(3.0, 3.0, 1.5), VoxelState::occupied);
  Esdf esdf;
  EsdfOptions o;
  o.max_distance = 3.0;
  esdf.compute(g, box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(5, 5, 2.5)), o);
  // Deeper is more negative, one resolution per voxel, down to -0.5 m at the centre.
  for (int k = 0; k < 5; ++k) {
    const Eigen::Vector3d c(2.05 + 0.1 * k, 2.45, 0.95);
    EXPECT_NEAR(esdf.distance(c), -0.1 * (k + 1), kFloatTol) << c.transpose();
  }
  EXPECT_NEAR(esdf.distance(Eigen::Vector3d(2.45, 2.45, 0.95)), -0.5, kFloatTol);
  EXPECT_LT(esdf.distance(Eigen::Vector3d(2.5, 2.5, 1.0)), -0.45);
  // The first free voxel outside is +0.1, so the interpolation crosses zero on the face.
  EXPECT_NEAR(esdf.distance(Eigen::Vector3d(1.95, 2.45, 0.95)), 0.1, kFloatTol);
  EXPECT_NEAR(esdf.distance(Eigen::Vector3d(2.0, 2.45, 0.95)), 0.0, kFloatTol);
  // Inside, the gradient points to the nearest way out (increasing distance).
  Eigen::Vector3d grad;
  esdf.distance(Eigen::Vector3d(2.12, 2.47, 0.97), &grad);
  EXPECT_TRUE(grad.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-5)) << grad.transpose();
}

TEST(EsdfCap, DistancesStopAtMaxDistanceOnBothSides) {
  TestGrid g(0.1);
  test::free_room(g, Eigen::Vector3d(8, 6, 2.5));
  g.set(Eigen::Vector3d(6, 1, 0), Eigen::Vector3d(7.5, 2.5, 2.5), VoxelState::occupied);  // 1.5 m thick
  const Eigen::AlignedBox3d window(Eigen::Vector3d(-0.1, -0.1, -0.1), Eigen::Vector3d(8.1, 6.1, 2.6));
  const Eigen::Vector3d middle(3.05, 3.05, 1.25), deep(6.75, 1.75, 1.25), near_wall(0.05, 3.05, 1.25);
  Esdf esdf;
  EsdfOptions o;
  o.max_distance = 5.0;
  esdf.compute(g, window, o);
  EXPECT_NEAR(esdf.distance(middle), 1.3, kFloatTol);  // to the floor at -0.05 and the ceiling at 2.55
  EXPECT_NEAR(esdf.distance(deep), -0.8, kFloatTol);   // to the free centres at x 5.95, 7.55 and y 0.95, 2.55
  o.max_distance = 0.5;
  esdf.compute(g, window, o);
  EXPECT_NEAR(esdf.distance(middle), 0.5, kFloatTol);
  EXPECT_NEAR(esdf.distance(deep), -0.5, kFloatTol);
  EXPECT_NEAR(esdf.distance(near_wall), 0.1, kFloatTol);  // below the cap: unchanged
  for (size_t i = 0; i < esdf.grid().size(); ++i) {
    const double v = esdf.voxel_distance(esdf.grid().cell(i));
    ASSERT_LE(std::abs(v), 0.5 + kFloatTol);
    ASSERT_GE(std::abs(v), 0.1 - kFloatTol);
  }
  // A window with no obstacle at all, and one entirely inside one.
  esdf.compute(g, box(Eigen::Vector3d(2, 2, 0.5), Eigen::Vector3d(3, 3, 1.5)), o);
  EXPECT_NEAR(esdf.distance(Eigen::Vector3d(2.5, 2.5, 1.0)), 0.5, kFloatTol);
  esdf.compute(g, box(Eigen::Vector3d(6.2, 1.2, 0.5), Eigen::Vector3d(7.2, 2.2, 1.5)), o);
  EXPECT_NEAR(esdf.distance(Eigen::Vector3d(6.7, 1.7, 1.0)), -0.5, kFloatTol);
}

TEST(EsdfUnknown, UnknownVoxelsAreObstaclesOnlyWhenAsked) {
  // Known free x in [0, 3] with a wall at x = 2.95; unknown for x < 0 inside the window.
  TestGrid g(0.1);
  g.set(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(3, 1, 1), VoxelState::free);
  g.set(Eigen::Vector3d(2.9, 0, 0), Eigen::Vector3d(3, 1, 1), VoxelState::occupied);
  const Eigen::AlignedBox3d window(Eigen::Vector3d(-0.5, 0, 0), Eigen::Vector3d(3, 1, 1));
  const Eigen::Vector3d first_free(0.05, 0.55, 0.55), unknown(-0.25, 0.55, 0.55);
  Esdf esdf;
  EsdfOptions o;
  o.max_distance = 5.0;
  o.unknown_is_occupied = false;
  esdf.compute(g, window, o);
  EXPECT_NEAR(esdf.distance(first_free), 2.9, kFloatTol);
  EXPECT_NEAR(esdf.distance(unknown), 3.2, kFloatTol);  // not an obstacle: positive
  o.unknown_is_occupied = true;
  esdf.compute(g, window, o);
  EXPECT_NEAR(esdf.distance(first_free), 0.1, kFloatTol);
  EXPECT_NEAR(esdf.distance(unknown), -0.3, kFloatTol);
  EXPECT_NEAR(esdf.distance(Eigen::Vector3d(1.45, 0.55, 0.55)), 1.5, kFloatTol);  // wall at 2.95 ties
}

TEST(EsdfGradient, MatchesCentralDifferencesInsideInterpolationCells) {
  TestGrid g(0.1);
  test::cluttered_room(g);
  Esdf esdf;
  EsdfOptions o;
  o.max_distance = 1.0;
  esdf.compute(g, box(Eigen::Vector3d(0.3, 0.3, 0.2), Eigen::Vector3d(7.7, 5.7, 2.3)), o);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(0.35, 7.65), uy(0.35, 5.65), uz(0.25, 2.25);
  const double res = esdf.grid().resolution, h = 1e-5;
  int steep = 0, tested = 0;
  while (tested < 2000) {
    const Eigen::Vector3d p(ux(rng), uy(rng), uz(rng));
    // The interpolation is smooth inside a cell between voxel centres and kinks on its faces:
    // stay away from the faces.
    const Eigen::Array3d frac = ((p - esdf.grid().origin) / res).array() - 0.5;
    const Eigen::Array3d off = frac - frac.floor();
    if ((off < 0.02).any() || (off > 0.98).any()) continue;
    ++tested;
    Eigen::Vector3d grad;
    const double d = esdf.distance(p, &grad);
    EXPECT_DOUBLE_EQ(d, esdf.distance(p));  // the gradient does not change the value
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(a) * h;
      const double numeric = (esdf.distance(p + e) - esdf.distance(p - e)) / (2 * h);
      ASSERT_NEAR(grad[a], numeric, 1e-6) << p.transpose() << " axis " << a;
    }
    steep += grad.norm() > 0.5;
  }
  EXPECT_GT(steep, 500);  // not a test of a flat field
}

TEST(EsdfGradient, PointsAwayFromAWall) {
  TestGrid g(0.1);
  test::wall_room(g, 0.0);  // wall voxels at x = 3.95 and 4.05
  Esdf esdf;
  esdf.compute(g, box(Eigen::Vector3d(-0.1, -0.1, -0.1), Eigen::Vector3d(8.1, 4.1, 2.6)));
  Eigen::Vector3d grad;
  EXPECT_NEAR(esdf.distance(Eigen::Vector3d(3.5, 1.0, 1.25), &grad), 0.45, kFloatTol);
  EXPECT_TRUE(grad.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-5)) << grad.transpose();
  EXPECT_NEAR(esdf.distance(Eigen::Vector3d(4.5, 1.0, 1.25), &grad), 0.45, kFloatTol);
  EXPECT_TRUE(grad.isApprox(Eigen::Vector3d(1, 0, 0), 1e-5)) << grad.transpose();
  // Both wall voxels touch free space: one voxel deep.
  EXPECT_NEAR(esdf.distance(Eigen::Vector3d(3.95, 1.05, 1.25)), -0.1, kFloatTol);
  EXPECT_NEAR(esdf.distance(Eigen::Vector3d(4.05, 1.05, 1.25)), -0.1, kFloatTol);
  // Near the floor the gradient points up.
  EXPECT_NEAR(esdf.distance(Eigen::Vector3d(2.0, 2.0, 0.3), &grad), 0.35, kFloatTol);
  EXPECT_TRUE(grad.isApprox(Eigen::Vector3d(0, 0, 1), 1e-5)) << grad.transpose();
}

TEST(EsdfWindow, OutsideTheWindowTheNearestWindowCellCounts) {
  TestGrid g(0.1);
  test::cluttered_room(g);
  Esdf esdf;
  esdf.compute(g, box(Eigen::Vector3d(1, 1, 0.5), Eigen::Vector3d(3, 3, 2)));
  // Beyond the +x face: the value on the plane of the last centres (x = 2.95), flat along x.
  Eigen::Vector3d grad_out, grad_in;
  const double out = esdf.distance(Eigen::Vector3d(10, 2.32, 1.03), &grad_out);
  const double in = esdf.distance(Eigen::Vector3d(2.95, 2.32, 1.03), &grad_in);
  EXPECT_NEAR(out, in, 1e-9);
  EXPECT_EQ(grad_out.x(), 0.0);
  EXPECT_NEAR(grad_out.y(), grad_in.y(), 1e-7);
  EXPECT_NEAR(grad_out.z(), grad_in.z(), 1e-7);
  EXPECT_GT(std::abs(grad_out.y()), 0.02);  // not a flat spot
  // Between the window's face and its last centres the field is already flat.
  EXPECT_DOUBLE_EQ(esdf.distance(Eigen::Vector3d(2.99, 2.32, 1.03)), out);
  // Beyond a corner: the corner voxel, no gradient.
  Eigen::Vector3d grad;
  EXPECT_DOUBLE_EQ(esdf.distance(Eigen::Vector3d(-5, -5, -5), &grad), esdf.voxel_distance(Eigen::Vector3i::Zero()));
  EXPECT_TRUE(grad.isZero(0.0)) << grad.transpose();
  const Eigen::Vector3i last = esdf.grid().dims - Eigen::Vector3i::Ones();
  EXPECT_DOUBLE_EQ(esdf.distance(Eigen::Vector3d(50, 50, 50)), esdf.voxel_distance(last));
  EXPECT_THROW(esdf.voxel_distance(last + Eigen::Vector3i(1, 0, 0)), Error);
  EXPECT_THROW(esdf.voxel_distance(Eigen::Vector3i(0, -1, 0)), Error);
  // A non-finite query is not clamped into a plausible value.
  EXPECT_TRUE(std::isnan(esdf.distance(Eigen::Vector3d(std::nan(""), 2, 1), &grad)));
  EXPECT_TRUE(grad.hasNaN());
}

TEST(EsdfWindow, ReusingTheObjectGivesTheSameFieldAsAFreshOne) {
  TestGrid g(0.1);
  test::cluttered_room(g);
  EsdfOptions o;
  o.unknown_is_occupied = true;
  const Eigen::AlignedBox3d big(Eigen::Vector3d(-0.5, -0.5, -0.2), Eigen::Vector3d(8.5, 6.5, 2.7));
  const Eigen::AlignedBox3d small(Eigen::Vector3d(1.23, 2.1, 0.4), Eigen::Vector3d(3.6, 3.3, 1.9));
  Esdf reused;
  for (const auto* w : {&big, &small, &big}) {
    reused.compute(g, *w, o);
    Esdf fresh;
    fresh.compute(g, *w, o);
    ASSERT_EQ(reused.grid().dims, fresh.grid().dims);
    for (size_t i = 0; i < fresh.grid().size(); ++i)
      ASSERT_EQ(reused.voxel_distance(fresh.grid().cell(i)), fresh.voxel_distance(fresh.grid().cell(i)));
  }
}

// The message of the qnav::Error `f` throws (empty if it throws nothing).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(EsdfErrors, BadWindowsAndOptionsAreRefusedByName) {
  TestGrid g(0.1);
  test::free_room(g, Eigen::Vector3d(2, 2, 2));
  Esdf esdf;
  EXPECT_NE(error_of([&] { esdf.distance(Eigen::Vector3d::Zero()); }).find("before compute"), std::string::npos);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::string not_finite =
      error_of([&] { esdf.compute(g, box(Eigen::Vector3d(0, nan, 0), Eigen::Vector3d(1, 1, 1))); });
  EXPECT_NE(not_finite.find("nan"), std::string::npos) << not_finite;
  EXPECT_NE(not_finite.find("not finite"), std::string::npos) << not_finite;
  const std::string empty = error_of([&] { esdf.compute(g, Eigen::AlignedBox3d()); });
  EXPECT_NE(empty.find("empty"), std::string::npos) << empty;
  const std::string flat = error_of([&] { esdf.compute(g, box(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 1, 1))); });
  EXPECT_NE(flat.find("(1, 1, 1)"), std::string::npos) << flat;
  const std::string huge =
      error_of([&] { esdf.compute(g, box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1e4, 1e4, 1e4))); });
  EXPECT_NE(huge.find("voxels"), std::string::npos) << huge;
  EXPECT_TRUE(esdf.empty());  // nothing computed by the refused calls
  EsdfOptions o;
  o.max_distance = 0.0;
  const std::string zero = error_of([&] { esdf.compute(g, box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1)), o); });
  EXPECT_NE(zero.find("max_distance 0"), std::string::npos) << zero;
  o.max_distance = nan;
  EXPECT_NE(error_of([&] { esdf.compute(g, box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1)), o); }).find("max_distance"),
            std::string::npos);
  // A refused call keeps the previous field.
  esdf.compute(g, box(Eigen::Vector3d(-0.1, -0.1, -0.1), Eigen::Vector3d(1, 1, 1)));
  EXPECT_THROW(esdf.compute(g, Eigen::AlignedBox3d()), Error);
  EXPECT_EQ(esdf.grid().dims, Eigen::Vector3i(11, 11, 11));
  EXPECT_NEAR(esdf.distance(Eigen::Vector3d(0.05, 0.55, 0.55)), 0.1, kFloatTol);
}

}  // namespace
}  // namespace qnav

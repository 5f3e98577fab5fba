// IG (Eq. 3) and Cov (Eq. 4) against hand-built maps, and the cylindrical sampling.
#include <gtest/gtest.h>

#include <cmath>

#include "qnav/exploration/cylinder_sampling.hpp"
#include "qnav/exploration/visibility.hpp"
#include "test_grid.hpp"

namespace qnav::exploration {
namespace {

using qnav::test::TestGrid;
using V = Eigen::Vector3d;

TEST(InformationGain, FacingAnUnknownBlockSeesMoreThanFacingAWall) {
  TestGrid map;
  // Known free around the viewpoint at (0, 0, 1); a wall 1 m ahead in +x; unknown beyond 1 m in -x.
  map.set(V(-1, -6, -4), V(1, 6, 6), VoxelState::free);
  map.set(V(1, -6, -4), V(1.1, 6, 6), VoxelState::occupied);
  Frustum f;
  InformationGain ig(f, 4.0 * M_PI / 180);
  const std::vector<int> g = ig.evaluate(map, V(0.05, 0.05, 1.05), {0.0, M_PI, M_PI / 2});
  EXPECT_EQ(g[0], 0);         // the wall hides everything
  EXPECT_GT(g[1], 1000);      // 3.5 m of unknown space in a 90° frustum
  EXPECT_GT(g[1], 2 * g[2]);  // sideways sees only a wedge of it
}

TEST(InformationGain, TheUnknownWorldGainIsTheMostAViewpointScores) {
  // An empty map is all unknown: every yaw scores the unknown-world gain (the frustum scale).
  TestGrid map;
  Frustum f;
  InformationGain ig(f, 10.0 * M_PI / 180);
  const int top = ig.unknown_world_gain(map.resolution());
  EXPECT_GT(top, 1000);
  const std::vector<int> g = ig.evaluate(map, V(0.05, 0.05, 1.05), {0.0, M_PI / 2, M_PI});
  for (int v : g) EXPECT_NEAR(v, top, 0.05 * top);
  // A wall 2 m ahead halves the reach: well under the scale.
  map.set(V(2.0, -6, -4), V(2.1, 6, 6), VoxelState::occupied);
  EXPECT_LT(ig.evaluate(map, V(0.05, 0.05, 1.05), {0.0}).front(), 0.7 * top);
}

TEST(InformationGain, OcclusionIsAwareOfNearerObstacles) {
  TestGrid map;
  map.set(V(-0.5, -3, -1), V(0.5, 3, 3), VoxelState::free);  // unknown beyond x = 0.5
  Frustum f;
  InformationGain ig(f, 4.0 * M_PI / 180);
  const int open = ig.evaluate(map, V(0.05, 0.05, 1.05), {0.0}).front();
  map.set(V(0.3, -0.3, 0.7), V(0.4, 0.4, 1.4), VoxelState::occupied);  // a screen right in front
  const int blocked = ig.evaluate(map, V(0.05, 0.05, 1.05), {0.0}).front();
  EXPECT_GT(open, 0);
  EXPECT_LT(blocked, open * 0.6);
}

TEST(BoxCoverage, FacingTheBoxBeatsEdgeOnAndOccluded) {
  TestGrid map;
  map.set(V(-4, -4, 0), V(4, 4, 3), VoxelState::free);
  // A thin, wide object (a TV): 0.1 m deep in x, 1 m wide in y, 0.8 m tall.
  const Eigen::AlignedBox3d box(V(0, -0.5, 0.8), V(0.1, 0.5, 1.6));
  map.set(box.min(), box.max(), VoxelState::occupied);
  const BoxCoverage cov(box, 0.05);
  Frustum f;
  const V front(1.6, 0.0, 1.2), side(0.05, 1.8, 1.2);
  const double face_on = cov.evaluate(map, front, M_PI, f, false);
  const double edge_on = cov.evaluate(map, side, -M_PI / 2, f, false);
  EXPECT_GT(face_on, 0.35);
  EXPECT_LT(face_on, 0.55);
  EXPECT_LT(edge_on, 0.1);
  EXPECT_GT(face_on, 3 * edge_on);
  // Looking away sees nothing.
  EXPECT_EQ(cov.evaluate(map, front, 0.0, f, false), 0.0);
  // A wall between the viewpoint and the box.
  map.set(V(0.8, -1.5, 0.0), V(0.9, 1.5, 2.5), VoxelState::occupied);
  EXPECT_LT(cov.evaluate(map, front, M_PI, f, false), 0.05);
  // Unknown space occludes only when asked to.
  TestGrid fog;
  fog.set(V(-4, -4, 0), V(0.7, 4, 3), VoxelState::free);
  fog.set(box.min(), box.max(), VoxelState::occupied);
  EXPECT_GT(cov.evaluate(fog, front, M_PI, f, false), 0.35);
  EXPECT_EQ(cov.evaluate(fog, front, M_PI, f, true), 0.0);
}

TEST(CylinderSampling, RingsAreSpacedAlongTheirLength) {
  CylinderSampling s;
  s.r_min = 1.0;
  s.r_max = 2.0;
  s.spacing = 0.5;
  s.height_span = 0.5;
  const auto pts = cylinder_samples(V(1, 2, 1), s);
  // Rings 1.0, 1.5, 2.0 m with round(2πr / 0.5) = 13, 19, 25 samples, at 3 heights.
  EXPECT_EQ(pts.size(), 3u * (13 + 19 + 25));
  for (const auto& p : pts) {
    const double r = std::hypot(p.x() - 1, p.y() - 2);
    EXPECT_GE(r, 1.0 - 1e-9);
    EXPECT_LE(r, 2.0 + 1e-9);
    EXPECT_LE(std::abs(p.z() - 1), 0.5 + 1e-9);
  }
  EXPECT_EQ(yaw_candidates(0.0, M_PI / 6).size(), 12u);
  EXPECT_NEAR(yaw_change(3.0, -3.0), 2 * M_PI - 6.0, 1e-12);
}

// Rings about a footprint: every sample lies exactly r from the footprint (a 2 m x 0.4 m
// bookcase's front viewpoints as near as its ends'), `spacing` apart along each ring.
TEST(CylinderSampling, FootprintRingsKeepTheirDistanceFromTheBox) {
  CylinderSampling s;
  s.r_min = 0.6;
  s.r_max = 1.1;
  s.spacing = 0.5;
  s.height_span = 0.0;
  const Eigen::AlignedBox3d box(V(1, 1, 0), V(3, 1.4, 2));
  const auto pts = footprint_ring_samples(box, s);
  // Perimeters 2 (2 + 0.4) + 2π r: 8.57 and 11.71 m, so 17 and 23 samples at one height.
  EXPECT_EQ(pts.size(), 17u + 23u);
  int front = 0;
  for (const auto& p : pts) {
    const Eigen::Vector2d q(p.x(), p.y());
    const Eigen::Vector2d nearest = q.cwiseMax(Eigen::Vector2d(1, 1)).cwiseMin(Eigen::Vector2d(3, 1.4));
    const double d = (q - nearest).norm();
    EXPECT_TRUE(std::abs(d - 0.6) < 1e-9 || std::abs(d - 1.1) < 1e-9) << p.transpose() << " at " << d;
    EXPECT_DOUBLE_EQ(p.z(), 1.0);
    front += p.x() > 1.2 && p.x() < 2.8 && p.y() < 1;  // facing the long side
  }
  EXPECT_GE(front, 6) << "the long side has viewpoints along it on both rings";
  // Neighbours on a ring are about `spacing` apart.
  for (size_t i = 1; i < 17; ++i) EXPECT_NEAR((pts[i] - pts[i - 1]).norm(), 8.57 / 17, 0.08);
  EXPECT_TRUE(footprint_ring_samples(Eigen::AlignedBox3d(), s).empty());
}

}  // namespace
}  // namespace qnav::exploration

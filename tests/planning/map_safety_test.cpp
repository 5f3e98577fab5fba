// Where the body may be on the online map (qnav/planning/map_safety.hpp): an occupied voxel is
// known only as its cube, so the body is kept `radius` from the cube, not from its centre. A
// reference that kept 0.3 m from voxel centres passed 0.213 m from a surface in the corner of a
// voxel, and 1.3 cm of tracking overshoot touched it (a collision at 0.19995 m against the
// 0.2 m body); this is the guarantee that removes that case.
#include "qnav/planning/map_safety.hpp"

#include <gtest/gtest.h>

#include <random>

#include "exploration/test_grid.hpp"
#include "planning/planning_maps.hpp"
#include "qnav/planning/geometric_route.hpp"
#include "qnav/mapping/voxel_traversal.hpp"

namespace qnav {
namespace {

using test::TestGrid;

// Known free space around one occupied voxel (the one whose centre is `centre`).
void one_voxel(TestGrid& g, const Eigen::Vector3d& centre) {
  g.set(centre - Eigen::Vector3d::Constant(1.0), centre + Eigen::Vector3d::Constant(1.0), VoxelState::free);
  g.set(centre, centre, VoxelState::occupied);
}

TEST(MapSafety, AVoxelBlocksTheBallThatReachesItsBoxNotOnlyItsCentre) {
  const Eigen::Vector3d c = voxel_center(Eigen::Vector3i(10, 10, 10), 0.1);
  TestGrid g(0.1);
  one_voxel(g, c);
  const double r = 0.25;
  // Along an axis: the box's face is 0.05 m nearer than the centre.
  EXPECT_EQ(body_class(g, c + Eigen::Vector3d(0.29, 0, 0), r), BodyClass::blocked);  // 0.24 m from the face
  EXPECT_EQ(body_class(g, c + Eigen::Vector3d(0.31, 0, 0), r), BodyClass::clear);    // 0.26 m from the face
  // Along the diagonal: the corner is 0.087 m nearer. 0.33 m from the centre is 0.243 m from
  // the corner (blocked, although a centre test at 0.25 m or even 0.3 m would pass it); 0.35 m
  // is 0.263 m from it.
  const Eigen::Vector3d diag = Eigen::Vector3d::Ones().normalized();
  EXPECT_EQ(body_class(g, c + 0.33 * diag, r), BodyClass::blocked);
  EXPECT_EQ(body_class(g, c + 0.35 * diag, r), BodyClass::clear);
}

TEST(MapSafety, APointThatFitsKeepsTheRadiusFromEverySurfaceInsideAnOccupiedVoxel) {
  // The surface that made a voxel occupied may lie anywhere in it. Every point the body fits
  // at is at least the radius from every point of every occupied cube.
  const Eigen::Vector3d c = voxel_center(Eigen::Vector3i(10, 10, 10), 0.1);
  TestGrid g(0.1);
  one_voxel(g, c);
  MapSafety s;
  s.radius = 0.25;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> around(-0.45, 0.45), inside(-0.05, 0.05);
  int fits = 0, blocked = 0;
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector3d p = c + Eigen::Vector3d(around(rng), around(rng), around(rng));
    if (!body_fits(g, p, s)) {
      ++blocked;
      continue;
    }
    ++fits;
    const Eigen::Vector3d nearest =
        p.cwiseMax(c - Eigen::Vector3d::Constant(0.05)).cwiseMin(c + Eigen::Vector3d::Constant(0.05));
    ASSERT_GE((p - nearest).norm(), s.radius - 1e-9) << p.transpose();
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d q = c + Eigen::Vector3d(inside(rng), inside(rng), inside(rng));
      ASSERT_GE((p - q).norm(), s.radius - 1e-9) << p.transpose() << " / " << q.transpose();
    }
  }
  // Both outcomes happen, so the assertions above were exercised.
  EXPECT_GT(fits, 500);
  EXPECT_GT(blocked, 500);
}

TEST(MapSafety, UnknownVoxelsCountByTheirBoxesToo) {
  const Eigen::Vector3d c = voxel_center(Eigen::Vector3i(10, 10, 10), 0.1);
  TestGrid g(0.1);
  g.set(c - Eigen::Vector3d::Constant(1.0), c + Eigen::Vector3d::Constant(1.0), VoxelState::free);
  g.set(c, c, VoxelState::unknown);
  EXPECT_EQ(body_class(g, c + Eigen::Vector3d(0.29, 0, 0), 0.25), BodyClass::touches_unknown);
  EXPECT_EQ(body_class(g, c + Eigen::Vector3d(0.31, 0, 0), 0.25), BodyClass::clear);
  MapSafety s;
  s.radius = 0.25;
  s.start = c + Eigen::Vector3d(0.5, 0, 0);
  s.free_start_radius = 0.1;
  EXPECT_FALSE(body_fits(g, c + Eigen::Vector3d(0.29, 0, 0), s));
  s.free_start_radius = 0.25;  // near the start the body is already there
  EXPECT_TRUE(body_fits(g, c + Eigen::Vector3d(0.29, 0, 0), s));
}

// A drone whose start is nearer than radius + margin to a wall (its start position, or new
// observations) is not stuck: within escape_radius the route may pass where the bare body fits.
TEST(GeometricRoute, LeavesAStartNearerThanTheMarginWithinTheEscapeRadius) {
  // The start lies in a dead-end corridor whose walls are 0.25 m from its centre line: the bare
  // body (0.2 m) fits there, radius + margin (0.3 m) nowhere, and the corridor opens into the
  // room 0.4 m ahead.
  TestGrid g(0.1);
  test::free_room(g, Eigen::Vector3d(4, 4, 2.5));
  g.set(Eigen::Vector3d(0.05, 2.35, 0.0), Eigen::Vector3d(1.35, 2.65, 2.5), VoxelState::occupied);
  g.set(Eigen::Vector3d(0.05, 1.45, 0.0), Eigen::Vector3d(1.35, 1.75, 2.5), VoxelState::occupied);
  RouteOptions o;
  o.safety.radius = 0.3;
  o.escape_clearance = 0.2;
  const Eigen::Vector3d start(1.05, 2.05, 1.25), goal(3.05, 2.05, 1.25);
  o.escape_radius = 0.0;
  EXPECT_TRUE(geometric_route(g, start, goal, o).path.empty()) << "no cell around the start keeps 0.3 m";
  o.escape_radius = 0.55;
  const Route r = geometric_route(g, start, goal, o);
  ASSERT_TRUE(r.reached);
  EXPECT_EQ(r.path.front(), start);
  EXPECT_EQ(r.path.back(), goal);
  // The bare body fits along the whole route, and beyond the escape radius the full radius does
  // (a few mm less: the line-of-sight test samples cells, not every point of a segment).
  MapSafety full = o.safety, bare = o.safety;
  full.radius = 0.29;
  bare.radius = 0.19;
  for (size_t i = 0; i + 1 < r.path.size(); ++i)
    for (int k = 0; k <= 20; ++k) {
      const Eigen::Vector3d p = r.path[i] + (r.path[i + 1] - r.path[i]) * (k / 20.0);
      if ((p - start).norm() > 0.65) {
        EXPECT_TRUE(body_fits(g, p, full)) << p.transpose();
      }
      EXPECT_TRUE(body_fits(g, p, bare)) << p.transpose();
    }
  // A corridor closed at its end: no way out is invented.
  g.set(Eigen::Vector3d(1.45, 1.45, 0.0), Eigen::Vector3d(1.75, 2.65, 2.5), VoxelState::occupied);
  EXPECT_TRUE(geometric_route(g, start, goal, o).path.empty());
}

}  // namespace
}  // namespace qnav

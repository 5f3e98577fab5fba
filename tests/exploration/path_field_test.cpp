// The safe A* field: detours around walls, the body margin, unknown space blocked or costly,
// unreachable targets, and the bounded A* for edge weights.
#include <gtest/gtest.h>

#include <cmath>

#include "qnav/exploration/safe_path_field.hpp"
#include "test_grid.hpp"

namespace qnav::exploration {
namespace {

using qnav::test::TestGrid;
using V = Eigen::Vector3d;

// A 6 x 4 m room, free from z 0 to 2.5, with a wall at x = 3 that has a 1 m gap at y in [3, 4].
void room_with_wall(TestGrid& map) {
  map.set(V(0, 0, 0), V(6, 4, 2.5), VoxelState::free);
  map.set(V(2.95, 0, 0), V(3.05, 3.0, 2.5), VoxelState::occupied);
}

SafePathOptions options() {
  SafePathOptions o;
  o.radius = 0.3;
  o.min_z = 0.5;
  o.max_z = 2.0;
  o.extent = Eigen::Vector2d(20, 20);
  o.cell = 0.1;
  return o;
}

TEST(SafePathField, GoesAroundWallsThroughTheGap) {
  TestGrid map;
  room_with_wall(map);
  SafePathField f(options());
  const V start(1.05, 1.05, 1.05), goal(5.05, 1.05, 1.05);
  f.update(map, start, {goal});
  const double d = f.distance(goal);
  ASSERT_TRUE(std::isfinite(d));
  // Via the gap near y = 3.5: about 2 * hypot(2, 2.4) = 6.2 m, well above the 4 m straight line.
  EXPECT_GT(d, 5.8);
  EXPECT_LT(d, 7.2);
  const auto path = f.path_to(goal);
  ASSERT_GE(path.size(), 2u);
  bool through_gap = false;
  for (const auto& p : path) through_gap |= std::abs(p.x() - 3.0) < 0.1 && p.y() > 3.0;
  EXPECT_TRUE(through_gap);
  // The A* between the same points agrees with the field.
  EXPECT_NEAR(f.astar_length(map, start, goal, 200000), d, 1e-3);
}

// A start a little below the flight band (min_z 0.5) grows the field from the nearest cell
// in the band; a start far outside it reaches nothing.
TEST(SafePathField, AStartJustBelowTheBandReachesTheRoom) {
  TestGrid map;
  room_with_wall(map);
  SafePathField f(options());
  const V goal(2.05, 1.05, 1.05);
  f.update(map, V(1.05, 1.05, 0.35), {goal});
  ASSERT_TRUE(std::isfinite(f.distance(goal)));
  EXPECT_NEAR(f.distance(goal), std::hypot(1.0, 0.5), 0.25);
  SafePathField far(options());
  far.update(map, V(1.05, 1.05, -1.0), {goal});
  EXPECT_FALSE(std::isfinite(far.distance(goal)));
}

// A drone already inside the body margin (0.1 m from the wall, radius 0.3) leaves through the
// blocked cells near it at escape_cost; without the escape nothing is reachable from there. A
// start in a clear cell is not affected.
TEST(SafePathField, AStartTooNearAWallEscapesAtACost) {
  TestGrid map;
  room_with_wall(map);
  const V start(2.85, 1.05, 1.05), goal(1.05, 1.05, 1.05);
  SafePathField f(options());
  f.update(map, start, {goal});
  ASSERT_TRUE(std::isfinite(f.distance(goal)));
  EXPECT_GT(f.distance(goal), 1.8 + 0.1);  // the first cells cost more
  EXPECT_LT(f.distance(goal), 1.8 + 4 * 0.4);
  SafePathOptions o = options();
  o.escape_radius = 0;
  SafePathField none(o);
  none.update(map, start, {goal});
  EXPECT_FALSE(std::isfinite(none.distance(goal)));
  SafePathField clear(options());
  clear.update(map, V(2.05, 1.05, 1.05), {goal});
  EXPECT_NEAR(clear.distance(goal), 1.0, 1e-3);
}

TEST(SafePathField, KeepsTheBodyMarginAndRespectsUnknownSpace) {
  TestGrid map;
  room_with_wall(map);
  map.set(V(2.9, 3.0, 0), V(3.1, 4.0, 2.5), VoxelState::unknown);  // the gap is unseen
  SafePathOptions o = options();
  SafePathField blocked(o);
  const V start(1.05, 1.05, 1.05), goal(5.05, 1.05, 1.05);
  blocked.update(map, start, {goal});
  EXPECT_FALSE(std::isfinite(blocked.distance(goal)));
  EXPECT_FALSE(blocked.passable(map, V(2.85, 1.0, 1.0)));  // 0.1 m from the wall: the body does not fit
  EXPECT_TRUE(blocked.passable(map, V(2.55, 1.05, 1.05)));
  o.unknown_blocked = false;
  o.unknown_cost = 4.0;
  SafePathField costly(o);
  costly.update(map, start, {goal});
  const double d = costly.distance(goal);
  ASSERT_TRUE(std::isfinite(d));
  EXPECT_GT(d, 6.2);  // the unknown stretch costs more than its length
}

TEST(SafePathField, SeesMapChangesAfterTheFirstUpdate) {
  TestGrid map;
  room_with_wall(map);
  SafePathField f(options());
  const V start(1.05, 1.05, 1.05), goal(5.05, 1.05, 1.05);
  f.update(map, start, {goal});
  ASSERT_TRUE(std::isfinite(f.distance(goal)));
  map.set(V(2.9, 3.0, 0), V(3.1, 4.0, 2.5), VoxelState::occupied);  // the gap closes
  f.update(map, start, {goal});
  EXPECT_FALSE(std::isfinite(f.distance(goal)));
  EXPECT_FALSE(std::isfinite(f.astar_length(map, start, goal)));
}

TEST(SafePathField, TheFieldIsTheShortestPathOnTheLatticeUpToItsBorder) {
  // A cluttered room touching the lattice's border (a 6 x 4 m lattice around the start), with
  // an unseen stretch next to the start that costs twice its length: every settled distance
  // must equal the separate bounded A*'s, and a field grown for a few targets must give those
  // targets the whole field's distances.
  TestGrid map;
  room_with_wall(map);
  map.set(V(1.5, 0.5, 0), V(1.7, 2.5, 1.6), VoxelState::occupied);  // a shelf
  map.set(V(4.0, 2.0, 0), V(4.6, 2.6, 0.9), VoxelState::occupied);  // a table below flying height
  map.set(V(0.6, 0.6, 0.5), V(1.4, 1.4, 2.5), VoxelState::unknown);  // unseen, around the start
  SafePathOptions o = options();
  o.extent = Eigen::Vector2d(6, 4);
  o.unknown_blocked = false;
  o.unknown_cost = 2.0;
  o.free_start_radius = 0.3;
  const V start(1.05, 1.05, 1.05);
  SafePathField whole(o), targeted(o);
  whole.update(map, start, {});
  std::vector<V> targets;
  for (double x = 0.35; x < 5.9; x += 0.7)
    for (double y = 0.35; y < 3.9; y += 0.7)
      for (double z : {0.55, 1.05, 1.95}) targets.push_back(V(x, y, z));
  targeted.update(map, start, targets);
  int finite = 0;
  for (const V& t : targets) {
    const double d = whole.distance(t);
    EXPECT_EQ(targeted.distance(t), d) << t.transpose();
    if (!std::isfinite(d)) continue;
    ++finite;
    EXPECT_NEAR(whole.astar_length(map, start, t, 1000000), d, 1e-4) << t.transpose();
  }
  // The lattice spans x -1.95..4.05 and y -0.95..3.05: it cuts the room and the wall's gap off,
  // so only the 72 targets on it in front of the wall can be reached, less the shelf's.
  EXPECT_GE(finite, 40);
  EXPECT_FALSE(std::isfinite(whole.distance(V(5.05, 1.05, 1.05))));  // off the lattice
}

TEST(SafePathField, AGoalDirectedFieldGivesItsTargetsTheSameDistancesAndSettlesFewerCells) {
  // The tour's fields: unknown space free (FUEL's lengths), a 20 x 20 m lattice around a 6 x 4 m
  // room, so an even field floods the unknown space around the room. Grown towards the box of
  // a few targets beyond the wall, the field must give them the even field's distances (up to
  // float rounding) and settle far fewer cells.
  TestGrid map;
  room_with_wall(map);
  map.set(V(1.5, 0.5, 0), V(1.7, 2.5, 1.6), VoxelState::occupied);  // a shelf
  SafePathOptions o = options();
  o.unknown_blocked = false;
  o.unknown_cost = 1.0;
  o.max_distance = 12.0;
  SafePathOptions d = o;
  d.goal_directed = true;
  SafePathField even(o), directed(d);
  const V start(1.05, 1.05, 1.05);
  const std::vector<V> targets = {V(5.05, 1.05, 1.05), V(4.55, 0.55, 1.55), V(5.45, 2.05, 0.65), V(1.05, 3.45, 1.05)};
  even.update(map, start, targets);
  directed.update(map, start, targets);
  for (const V& t : targets) {
    ASSERT_TRUE(std::isfinite(even.distance(t))) << t.transpose();
    EXPECT_NEAR(directed.distance(t), even.distance(t), 1e-4) << t.transpose();
  }
  EXPECT_GT(even.distance(targets[0]), 4.5);  // round the wall (4 m straight), not through it
  EXPECT_LT(directed.settled_cells() * 2, even.settled_cells())
      << directed.settled_cells() << " of " << even.settled_cells();
  // With no targets the field is the whole even field either way.
  directed.update(map, start, {});
  even.update(map, start, {});
  EXPECT_EQ(directed.settled_cells(), even.settled_cells());
  EXPECT_EQ(directed.distance(V(4.05, 3.55, 1.05)), even.distance(V(4.05, 3.55, 1.05)));
}

}  // namespace
}  // namespace qnav::exploration

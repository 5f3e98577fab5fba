// The in-flight check of a committed reference (qnav/planning/reference_watch.hpp): a new
// obstacle on the part still to be flown interrupts; what is flown already, what lies past the
// commit time and what the map already held when the reference was planned do not.
#include "qnav/planning/reference_watch.hpp"

#include <gtest/gtest.h>

#include "exploration/test_grid.hpp"
#include "planning/planning_maps.hpp"
#include "qnav/error.hpp"
#include "qnav/planning/time_parametrization.hpp"

namespace qnav {
namespace {

using test::TestGrid;
using V = Eigen::Vector3d;

Trajectory line(const V& a, const V& b, double commit_time = 0.0) {
  TimeParametrizationOptions o;
  o.v_max = 2.0;
  o.a_max = 2.0;
  Trajectory t = time_parametrize({a, b}, 0.0, 0.0, o);
  t.commit_time = commit_time;
  return t;
}

// The time at which the reference first passes x.
double time_at_x(const Trajectory& t, double x) {
  for (const auto& s : t.samples)
    if (s.position.x() >= x) return s.t - t.samples.front().t;
  return t.duration();
}

// A post 0.2 m wide across the line y = 2, z = 1.2 at x (occupied, as a new frame would map it).
void post(TestGrid& g, double x) {
  g.set(V(x - 0.1, 1.9, 0), V(x + 0.1, 2.1, 2.5), VoxelState::occupied);
}

TEST(ReferenceWatch, ANewObstacleOnTheRestInterruptsAndOneBehindDoesNot) {
  TestGrid g;
  test::free_room(g, V(8, 4, 2.5));
  const Trajectory ref = line(V(1, 2, 1.2), V(7, 2, 1.2));
  ReferenceWatch w;
  w.watch(ref, g);
  EXPECT_TRUE(w.watching());
  EXPECT_TRUE(w.still_clear(ref, 0.5, g));
  post(g, 5.0);
  EXPECT_FALSE(w.still_clear(ref, 0.5, g)) << "the post stands on the part still to be flown";
  EXPECT_TRUE(w.still_clear(ref, time_at_x(ref, 6.0), g)) << "flown past it already (more than the 0.2 s lag)";
  EXPECT_FALSE(w.still_clear(ref, time_at_x(ref, 5.4), g)) << "just past: within the lag the drone may still be before it";
}

TEST(ReferenceWatch, OnlyThePartFlownBeforeTheNextDecisionIsWatched) {
  TestGrid g;
  test::free_room(g, V(8, 4, 2.5));
  Trajectory ref = line(V(1, 2, 1.2), V(7, 2, 1.2));
  ref.commit_time = time_at_x(ref, 3.0);  // the next decision comes at x = 3 and checks the rest
  ReferenceWatch w;
  w.watch(ref, g);
  post(g, 5.0);
  EXPECT_TRUE(w.still_clear(ref, 0.2, g));
  post(g, 2.5);
  EXPECT_FALSE(w.still_clear(ref, 0.2, g));
}

TEST(ReferenceWatch, WhatTheMapHeldAtPlanTimeDoesNotInterrupt) {
  // A start in a pocket: a surface 0.15 m beside the first metre (the planner let the reference
  // leave it); only an obstacle the map did not hold then counts.
  TestGrid g;
  test::free_room(g, V(8, 4, 2.5));
  g.set(V(0.5, 2.2, 0), V(2.0, 2.3, 2.5), VoxelState::occupied);
  const Trajectory ref = line(V(1, 2, 1.2), V(7, 2, 1.2));
  ReferenceWatch w;
  w.watch(ref, g);
  EXPECT_TRUE(w.still_clear(ref, 0.1, g));
  post(g, 6.0);
  EXPECT_FALSE(w.still_clear(ref, 0.1, g));
}

TEST(ReferenceWatch, AnEmptyWatchFliesOnAndAnotherReferenceIsAnError) {
  TestGrid g;
  test::free_room(g, V(8, 4, 2.5));
  const Trajectory ref = line(V(1, 2, 1.2), V(7, 2, 1.2));
  ReferenceWatch w;
  EXPECT_TRUE(w.still_clear(ref, 0.0, g)) << "nothing watched";
  w.watch(ref, g);
  const Trajectory other = line(V(1, 1, 1.2), V(3, 1, 1.2));
  EXPECT_THROW(w.still_clear(other, 0.0, g), Error);
  w.forget();
  EXPECT_FALSE(w.watching());
  EXPECT_THROW(ReferenceWatch({0.0, 0.05}), Error);
}

}  // namespace
}  // namespace qnav

// The planner plugins on hand-built maps, flown with perfect tracking (each decision starts at
// the last reference's state at its commit time): `bspline` (hybrid A* + Ceres B-spline + ESDF,
// continuous replanning), `direct_velocity` (the "w/o Trajectory Planner" ablation) and the
// parameters' errors.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "planning/planning_maps.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/planning/map_safety.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/trajectory_planner.hpp"
#include "qnav/trajectory/yaw_profile.hpp"

namespace qnav {
namespace {

using test::TestGrid;
using V = Eigen::Vector3d;

PluginRegistry& registry() {
  static PluginRegistry reg({QNAV_BUILD_PLUGIN_DIR});
  return reg;
}

std::unique_ptr<TrajectoryPlanner> planner(const std::string& type, const YAML::Node& extra = YAML::Node()) {
  static const Settings settings;
  StageConfig sc = StageConfig::of_type(type);
  sc.key_path = "pipeline.trajectory_planner";
  if (extra.IsMap())
    for (const auto& kv : extra) sc.node[kv.first.as<std::string>()] = kv.second;
  return registry().create<TrajectoryPlanner>(sc, settings);
}

// The sample of `t` at its commit time (the last sample when it is flown to the end).
const TrajectorySample& committed(const Trajectory& t) {
  if (t.commit_time <= 0) return t.samples.back();
  for (const auto& s : t.samples)
    if (s.t - t.samples.front().t >= t.commit_time - 1e-9) return s;
  return t.samples.back();
}

// What every reference the planner delivers must satisfy: the body clear of occupied and
// unknown voxels at every sample, |v| <= v_max, |a| <= a_max, |yaw rate| <= the limit.
void expect_flyable(const Trajectory& t, const OccupancyMap& map, const V& start, const std::string& what) {
  const Settings s;
  MapSafety safety;
  safety.radius = s.agent.body_radius + 0.1 - 1e-6;
  safety.start = start;
  safety.min_z = 0.3 - 1e-6;
  safety.max_z = 2.4 + 1e-6;
  ASSERT_GE(t.samples.size(), 2u) << what;
  for (const auto& x : t.samples) {
    ASSERT_TRUE(body_fits(map, x.position, safety)) << what << ": sample at t=" << x.t << " " << x.position.transpose();
    ASSERT_LE(x.velocity.norm(), s.agent.v_max + 1e-6) << what << " t=" << x.t;
    ASSERT_LE(x.acceleration.norm(), s.agent.a_max + 1e-6) << what << " t=" << x.t;
    ASSERT_LE(std::abs(x.yaw_rate), s.agent.yaw_rate_max_deg * M_PI / 180 + 1e-6) << what << " t=" << x.t;
  }
}

struct Flight {
  int plans = 0;
  bool arrived = false;
  V final_position = V::Zero();
};

// Flies decisions to `goal` with perfect tracking until a reference is flown to its end.
Flight fly_to(TrajectoryPlanner& p, const OccupancyMap& map, const V& from, const Viewpoint& goal,
              const std::string& what) {
  PlannerInput in;
  in.start = Pose::from_position_yaw(from, 0.0);
  in.goal = goal;
  in.map = &map;
  Flight f;
  for (; f.plans < 40; ++f.plans) {
    const Trajectory t = p.plan(in);
    expect_flyable(t, map, in.start.position, what + " plan " + std::to_string(f.plans));
    if (::testing::Test::HasFatalFailure()) return f;
    // Continuity: the reference starts at the state the drone is in.
    EXPECT_NEAR((t.samples.front().position - in.start.position).norm(), 0.0, 1e-6) << what;
    EXPECT_NEAR((t.samples.front().velocity - in.start_velocity).norm(), 0.0, 1e-6) << what;
    const TrajectorySample& c = committed(t);
    in.start = Pose::from_position_yaw(c.position, c.yaw);
    in.start_velocity = c.velocity;
    in.start_acceleration = c.acceleration;
    in.start_yaw_rate = c.yaw_rate;
    if (t.commit_time <= 0) {
      f.arrived = true;
      ++f.plans;
      break;
    }
  }
  f.final_position = in.start.position;
  return f;
}

TEST(BsplinePlanner, FliesThroughADoorwayWithoutStoppingBetweenDecisions) {
  TestGrid map;
  test::wall_room(map, 1.0);
  auto p = planner("bspline");
  Viewpoint goal;
  goal.position = V(7, 2, 1.2);
  goal.yaw = M_PI / 2;
  const Flight f = fly_to(*p, map, V(1, 1, 1.2), goal, "doorway");
  ASSERT_FALSE(HasFatalFailure());
  EXPECT_TRUE(f.arrived);
  EXPECT_GE(f.plans, 3);  // 6+ m at 2 m/s with 1.5 s commits: several decisions, none from rest
  EXPECT_LT((f.final_position - goal.position).norm(), 0.05);
}

TEST(BsplinePlanner, YawAlongLooksWhereItFliesWithinTheRateLimit) {
  TestGrid map;
  test::wall_room(map, 1.0);
  auto p = planner("bspline", YAML::Load("{yaw: along}"));
  PlannerInput in;
  in.start = Pose::from_position_yaw(V(1, 1, 1.2), -M_PI / 2);  // camera facing away from the flight
  in.goal.position = V(7, 2, 1.2);
  in.goal.yaw = M_PI;
  in.map = &map;
  const Trajectory t = p->plan(in);
  expect_flyable(t, map, in.start.position, "yaw along");  // the yaw rate limit included
  ASSERT_FALSE(HasFatalFailure());
  // Once turned (100 deg: 1.1 s at 90 deg/s), the camera looks within 10 deg of the direction of
  // travel wherever the drone is fast, until the last turn to the node's yaw (up to 2 s).
  int fast = 0;
  for (const auto& s : t.samples) {
    if (s.t < 1.3 || s.t > t.duration() - 2.1 || std::hypot(s.velocity.x(), s.velocity.y()) < 1.0) continue;
    ++fast;
    EXPECT_LT(std::abs(wrap_angle(s.yaw - std::atan2(s.velocity.y(), s.velocity.x()))), 10 * M_PI / 180) << "t=" << s.t;
  }
  EXPECT_GT(fast, 0);
}

TEST(BsplinePlanner, FliesThroughAClutteredRoom) {
  TestGrid map;
  test::cluttered_room(map);
  auto p = planner("bspline");
  Viewpoint goal;
  goal.position = V(7.5, 3, 1.2);
  goal.yaw = 0;
  const Flight f = fly_to(*p, map, V(0.5, 3, 1.2), goal, "cluttered");
  ASSERT_FALSE(HasFatalFailure());
  EXPECT_TRUE(f.arrived);
  EXPECT_LT((f.final_position - goal.position).norm(), 0.05);
}

TEST(BsplinePlanner, ANodeBesideTheStartGivesAShortFlyableReference) {
  // A node a few millimetres from the drone (the policy chose the node it is at, with another
  // yaw): the front end's path lasts microseconds. The reference must still be flyable, short
  // and end at the node (once its spline was fitted over that duration and the feasibility
  // pass asked for tens of thousands of knots).
  TestGrid map;
  test::wall_room(map, 1.0);
  for (const double offset : {0.0005, 0.002, 0.01}) {
    auto p = planner("bspline");
    Viewpoint goal;
    goal.position = V(1 + offset, 1, 1.2);
    goal.yaw = M_PI / 2;
    const std::string what = "node " + std::to_string(offset) + " m away";
    const Flight f = fly_to(*p, map, V(1, 1, 1.2), goal, what);
    ASSERT_FALSE(HasFatalFailure()) << what;
    EXPECT_TRUE(f.arrived) << what;
    EXPECT_LE(f.plans, 3) << what;
    EXPECT_LT((f.final_position - goal.position).norm(), 0.05) << what;
  }
}

// A turn that outlasts the flight is finished in place: the held samples reach the profile's
// end, the node's yaw exactly, also when the turn (1 rad at 90 deg/s, 0.637 s) does not end on
// the sample grid.
TEST(BsplinePlanner, AHeldTurnEndsAtTheNodesYaw) {
  TestGrid map;
  test::wall_room(map, 1.0);
  for (const char* mode : {"early", "spread", "along"}) {
    auto p = planner("bspline", YAML::Load(std::string("{yaw: ") + mode + "}"));
    PlannerInput in;
    in.map = &map;
    in.start = Pose::from_position_yaw(V(1, 1, 1.2), 0.0);
    in.goal.position = V(1.001, 1, 1.2);
    in.goal.yaw = 1.0;
    const Trajectory t = p->plan(in);
    ASSERT_GE(t.samples.size(), 2u) << mode;
    EXPECT_NEAR(t.samples.back().yaw, 1.0, 1e-6) << mode;
    EXPECT_GE(t.duration(), 1.0 / (M_PI / 2) - 1e-6) << mode;
    for (size_t i = 1; i < t.samples.size(); ++i) {
      EXPECT_GT(t.samples[i].t, t.samples[i - 1].t) << mode << " sample " << i;
      EXPECT_LE(std::abs(t.samples[i].yaw_rate), M_PI / 2 + 1e-6) << mode << " sample " << i;
    }
  }
}

TEST(BsplinePlanner, ContinuesAClearReferenceAndReplansWhenAnObstacleAppearsOnIt) {
  TestGrid map;
  test::free_room(map, V(10, 4, 2.5));
  auto p = planner("bspline", YAML::Load("{horizon: 8.0}"));
  PlannerInput in;
  in.start = Pose::from_position_yaw(V(1, 2, 1.2), 0.0);
  in.goal.position = V(9, 2, 1.2);
  in.map = &map;
  const Trajectory first = p->plan(in);
  ASSERT_GT(first.commit_time, 0.0);
  const TrajectorySample c = committed(first);
  in.start = Pose::from_position_yaw(c.position, c.yaw);
  in.start_velocity = c.velocity;
  in.start_acceleration = c.acceleration;
  // Nothing changed: the rest of the first reference is flown on, sample for sample.
  const Trajectory second = p->plan(in);
  ASSERT_GE(second.samples.size(), 2u);
  size_t k = 0;
  while (k < first.samples.size() && first.samples[k].t < c.t - 1e-9) ++k;
  for (size_t i = 0; i < 10 && i < second.samples.size(); ++i)
    EXPECT_NEAR((second.samples[i].position - first.samples[k + i].position).norm(), 0.0, 1e-9) << i;
  // A new obstacle on the remaining part (far enough ahead to swerve at 2 m/s): a replan from
  // the same state goes around it.
  const TrajectorySample c2 = committed(second);
  ASSERT_LT(c2.position.x(), 5.0);
  map.set(V(c2.position.x() + 2.5, 1.5, 0), V(c2.position.x() + 2.9, 2.5, 2.5), VoxelState::occupied);
  in.start = Pose::from_position_yaw(c2.position, c2.yaw);
  in.start_velocity = c2.velocity;
  in.start_acceleration = c2.acceleration;
  const Trajectory third = p->plan(in);
  expect_flyable(third, map, in.start.position, "after the new obstacle");
  EXPECT_NEAR((third.samples.front().position - c2.position).norm(), 0.0, 1e-6);
  EXPECT_NEAR((third.samples.front().velocity - c2.velocity).norm(), 0.0, 1e-6);
  double off_axis = 0;
  for (const auto& s : third.samples) off_axis = std::max(off_axis, std::abs(s.position.y() - 2.0));
  EXPECT_GT(off_axis, 0.5);  // the block spans y 1.5..2.5: the new reference leaves the straight line
}

TEST(BsplinePlanner, TakesControlBackWhenAnObstacleAppearsOnTheCommittedPartInFlight) {
  for (const bool replan : {true, false}) {
    TestGrid map;
    test::free_room(map, V(10, 4, 2.5));
    auto p = planner("bspline", YAML::Load(std::string("{horizon: 8.0, replan_in_flight: ") + (replan ? "true" : "false") + "}"));
    PlannerInput in;
    in.start = Pose::from_position_yaw(V(1, 2, 1.2), 0.0);
    in.goal.position = V(9, 2, 1.2);
    in.map = &map;
    const Trajectory t = p->plan(in);
    ASSERT_GT(t.commit_time, 0.0);
    EXPECT_TRUE(p->still_clear(t, 0.1, &map));
    // A post seen just before the commit time, right past the commit point: the drone (0.05 s
    // before the commit point, within tracking_tolerance of it) must not continue from there.
    const TrajectorySample& c = committed(t);
    size_t k = 0;
    while (k + 1 < t.samples.size() && t.samples[k + 1].t <= c.t - 0.05 + 1e-9) ++k;
    const TrajectorySample& now = t.samples[k];
    ASSERT_LT((c.position - now.position).norm(), 0.2);
    const double x = c.position.x() + 0.3;  // its box 0.2 m past the commit point: within the 0.25 m ball
    map.set(V(x - 0.1, 1.8, 0), V(x + 0.1, 2.2, 2.5), VoxelState::occupied);
    EXPECT_EQ(p->still_clear(t, now.t - t.samples.front().t, &map), !replan)
        << (replan ? "replan_in_flight" : "checked at the next decision only");
    if (!replan) continue;
    // The next decision starts from where the drone is (moving), not from the commit point.
    in.start = Pose::from_position_yaw(now.position, now.yaw);
    in.start_velocity = now.velocity;
    in.start_acceleration = now.acceleration;
    const Trajectory next = p->plan(in);
    ASSERT_GE(next.samples.size(), 2u);
    EXPECT_NEAR((next.samples.front().position - now.position).norm(), 0.0, 1e-6);
    for (const auto& s : next.samples)
      ASSERT_TRUE(body_fits(map, s.position, MapSafety{0.2, false, now.position})) << "t=" << s.t << " " << s.position.transpose();
  }
}

TEST(BsplinePlanner, BrakesHarderWhenAWallAppearsTooNearToStopAtAMax) {
  // At 2 m/s a wall whose face is 1 m ahead: a stop at a_max (2 m/s^2) takes 1 m, and the body
  // needs 0.3 m more (radius, margin, half a voxel); nothing within a_max avoids it (the opening
  // is far to the side). A stop at 1.5 a_max takes 0.67 m.
  TestGrid map;
  test::free_room(map, V(10, 4, 2.5));
  map.set(V(4.0, 0, 0), V(4.2, 3.2, 2.5), VoxelState::occupied);
  PlannerInput in;
  in.start = Pose::from_position_yaw(V(3, 1, 1.2), 0.0);
  in.start_velocity = V(2, 0, 0);
  in.goal.position = V(6, 1, 1.2);
  in.map = &map;
  const Settings s;
  const Trajectory t = planner("bspline", YAML::Load("{emergency_braking: 1.5}"))->plan(in);
  ASSERT_GE(t.samples.size(), 2u);
  EXPECT_NEAR((t.samples.front().velocity - in.start_velocity).norm(), 0.0, 1e-9);  // from the state it is in
  EXPECT_NEAR(t.samples.back().velocity.norm(), 0.0, 1e-9);                          // to rest
  EXPECT_LE(t.commit_time, 0.0);                                                     // flown to its end
  double a = 0;
  for (const auto& x : t.samples) {
    ASSERT_TRUE(body_fits(map, x.position, MapSafety{s.agent.body_radius, false, in.start.position}))
        << "t=" << x.t << " " << x.position.transpose();
    a = std::max(a, x.acceleration.norm());
  }
  EXPECT_GT(a, s.agent.a_max + 0.5);       // harder than a_max ...
  EXPECT_LE(a, 1.5 * s.agent.a_max + 1e-9);  // ... within emergency_braking x a_max
  // Without it (the default, every reference within a_max) the last fallback is the geometric
  // path from rest: the drone, still at 2 m/s, is not where that reference says it is.
  const Trajectory g = planner("bspline")->plan(in);
  ASSERT_GE(g.samples.size(), 2u);
  EXPECT_NEAR(g.samples.front().velocity.norm(), 0.0, 1e-9);
}

TEST(BsplinePlanner, SteersWhileBrakingWithinAMaxBeforeBrakingHarder) {
  // At 2 m/s along y = 0.7, a wall ahead from y = 0.9 (its face 1 m ahead) leaves 0.2 m beside
  // the body where 0.25 m is needed: the straight stop at a_max ends at the wall's face. A stop
  // that drifts 0.1 m to the side while it brakes is clear within a_max (a straight one at
  // 1.5 a_max would be too, but is not needed). The pocket beside the wall is closed 0.5 m
  // behind it; the way on is round the wall's far end.
  TestGrid map;
  test::free_room(map, V(10, 4, 2.5));
  map.set(V(4.0, 0.9, 0), V(4.2, 3.4, 2.5), VoxelState::occupied);
  map.set(V(4.7, 0, 0), V(4.9, 0.9, 2.5), VoxelState::occupied);
  PlannerInput in;
  in.start = Pose::from_position_yaw(V(3, 0.7, 1.2), 0.0);
  in.start_velocity = V(2, 0, 0);
  in.goal.position = V(6, 2, 1.2);
  in.map = &map;
  const Settings s;
  const Trajectory t = planner("bspline")->plan(in);
  ASSERT_GE(t.samples.size(), 2u);
  EXPECT_NEAR((t.samples.front().velocity - in.start_velocity).norm(), 0.0, 1e-9);
  EXPECT_NEAR(t.samples.back().velocity.norm(), 0.0, 1e-9);
  double a = 0, drift = 0;
  for (const auto& x : t.samples) {
    ASSERT_TRUE(body_fits(map, x.position, MapSafety{s.agent.body_radius, false, in.start.position}))
        << "t=" << x.t << " " << x.position.transpose();
    a = std::max(a, x.acceleration.norm());
    drift = std::max(drift, std::abs(x.position.y() - 0.7));
  }
  EXPECT_LE(a, s.agent.a_max + 1e-9);
  EXPECT_GT(drift, 0.05);
}

TEST(BsplinePlanner, FallsBackWhenTheFrontEndFails) {
  TestGrid map;
  test::wall_room(map, 1.0);
  // One expansion, 4.2 m from the node (beyond the 3 m one-shot distance): the front end cannot
  // succeed, so the geometric route seeds the spline.
  auto p = planner("bspline", YAML::Load("{kinodynamic_expansions: 1}"));
  Viewpoint goal;
  goal.position = V(6, 2, 1.2);
  const Flight f = fly_to(*p, map, V(2, 0.8, 1.2), goal, "fallback");
  ASSERT_FALSE(HasFatalFailure());
  EXPECT_TRUE(f.arrived);
  EXPECT_LT((f.final_position - goal.position).norm(), 0.05);
}

TEST(BsplinePlanner, UnreachableNodeGivesNoTrajectory) {
  TestGrid map;
  test::wall_room(map, 0.0);  // the wall has no opening
  auto p = planner("bspline", YAML::Load("{partial_min_progress: 0.0}"));
  PlannerInput in;
  in.start = Pose::from_position_yaw(V(1, 2, 1.2), 0.0);
  in.goal.position = V(7, 2, 1.2);
  in.map = &map;
  EXPECT_TRUE(p->plan(in).samples.empty());
  in.map = nullptr;
  EXPECT_TRUE(p->plan(in).samples.empty());
}

TEST(BsplinePlanner, ParametersAreChecked) {
  try {
    planner("bspline", YAML::Load("{knot_interval: 0.0}"));
    FAIL() << "knot_interval 0 was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("pipeline.trajectory_planner.knot_interval"), std::string::npos) << e.what();
  }
}

TEST(DirectVelocity, HoldsOneVelocityAndYawRateCommandForOneControlPeriod) {
  const Settings s;
  auto p = planner("direct_velocity", YAML::Load("{control_period: 0.5}"));
  PlannerInput in;
  in.start = Pose::from_position_yaw(V(0, 0, 1), 0.0);
  in.goal.position = V(3, 4, 1);  // 5 m away: full speed along (0.6, 0.8)
  in.goal.yaw = M_PI;             // a half turn: yaw rate at its limit
  const Trajectory far = p->plan(in);  // no map needed: no search
  ASSERT_GE(far.samples.size(), 2u);
  EXPECT_DOUBLE_EQ(far.commit_time, 0.5);
  EXPECT_NEAR(far.duration(), 0.5, 1e-9);
  for (const auto& x : far.samples) {
    EXPECT_NEAR((x.velocity - V(0.6, 0.8, 0) * s.agent.v_max).norm(), 0.0, 1e-9);
    EXPECT_NEAR(std::abs(x.yaw_rate), s.agent.yaw_rate_max_deg * M_PI / 180, 1e-9);
    EXPECT_NEAR((x.position - (in.start.position + x.velocity * x.t)).norm(), 0.0, 1e-9);
  }
  // Near the node the command reaches it within the period instead of overshooting.
  in.goal.position = V(0.4, 0, 1);
  in.goal.yaw = 0.1;
  const Trajectory near = p->plan(in);
  EXPECT_NEAR((near.samples.back().position - in.goal.position).norm(), 0.0, 1e-9);
  EXPECT_NEAR(near.samples.back().yaw, 0.1, 1e-9);
  // At the node already: no command (the loop drops the node and asks the policy again).
  in.start = Pose::from_position_yaw(V(0.4, 0, 1), 0.1);
  EXPECT_TRUE(p->plan(in).samples.empty());
  // It does not look at the map: a wall in the way is flown into (what the ablation measures).
  TestGrid map;
  test::wall_room(map, 0.0);
  in.map = &map;
  in.start = Pose::from_position_yaw(V(3.5, 2, 1.2), 0.0);
  in.goal.position = V(6, 2, 1.2);
  const Trajectory blind = p->plan(in);
  EXPECT_GT(blind.samples.back().position.x(), 3.9 - 0.3);  // into the wall's clearance
}

}  // namespace
}  // namespace qnav

// navigate() on test-double stages: stops, reselection, planning failures, running out of
// nodes, collisions, and the perception path (memory graph, shortcut suspects) it feeds.
#include <gtest/gtest.h>

#include <cmath>

#include "loop_doubles.hpp"

using namespace qnav;
using namespace qnav::test;

namespace {

struct Loop {
  Loop() {
    auto e = std::make_unique<ScriptedEnvironment>();
    auto g = std::make_unique<FixedNodes>();
    auto pl = std::make_unique<LinePlanner>();
    auto st = std::make_unique<StopAt>();
    env = e.get(), gen = g.get(), planner = pl.get(), stop = st.get();
    p.environment = std::move(e);
    p.node_generators.emplace_back("fixed", std::move(g));
    p.selection_policy = std::make_unique<HighestScore>();
    p.trajectory_planner = std::move(pl);
    p.stop_criterion = std::move(st);
    episode.episode_id = "e0";
    episode.start = Pose::from_position_yaw({0, 0, 1}, 0);
  }
  static ActionNode node(double x, double score) {
    ActionNode n;
    n.viewpoint.position = {x, 0, 1};
    n.viewpoint.score = score;
    return n;
  }
  NavigationOutcome run(NavigationObserver* observer = nullptr) {
    return navigate(p, episode, ImageRGB(8, 8, 50), options, observer);
  }
  Pipeline p;
  Episode episode;
  NavigatorOptions options;
  ScriptedEnvironment* env;
  FixedNodes* gen;
  LinePlanner* planner;
  StopAt* stop;
};

struct DecisionLog final : NavigationObserver {
  void on_decision(int, const Observation&, const OccupancyMap*, const std::vector<ActionNode>& nodes, int chosen) override {
    offered.push_back(nodes.size());
    flown.push_back(chosen);
  }
  void on_memory(int, const MemoryGraph& m) override { memory_objects.push_back(m.objects().size()); }
  void on_tour(int, const std::vector<Viewpoint>& tour) override { tours.push_back(tour.size()); }
  std::vector<size_t> offered;
  std::vector<size_t> tours;
  std::vector<int> flown;
  std::vector<size_t> memory_objects;
};

// Perception stages on the loop: a detector that reports one chair (16 pixels at 2 m in the
// doubles' 8x8 depth; on the first `only_first` images only, -1: all), constant encoders and,
// with `match_count` >= 0, a matcher that finds that many matches.
FixedDetector* add_chair_perception(Loop& l, int only_first = -1, int match_count = -1) {
  auto det = std::make_unique<FixedDetector>();
  Detection d;
  d.x0 = 2, d.y0 = 2, d.x1 = 6, d.y1 = 6;
  d.label = "chair";
  d.score = 0.9f;
  det->detections = {d};
  det->only_first = only_first;
  FixedDetector* detector = det.get();
  l.p.detector = std::move(det);
  l.p.observation_encoder = std::make_unique<ConstantObservationEncoder>();
  l.p.object_encoder = std::make_unique<ConstantObjectEncoder>();
  if (match_count >= 0) {
    auto matcher = std::make_unique<FixedMatcher>();
    matcher->count = match_count;
    l.p.feature_matcher = std::move(matcher);
  }
  l.p.settings.memory.min_object_pixels = 10;
  return detector;
}

TEST(Navigator, StopAtStepZeroFliesNothing) {
  Loop l;
  l.stop->at = 0;
  l.gen->nodes = {Loop::node(1, 1)};
  const NavigationOutcome o = l.run();
  EXPECT_EQ(o.termination, Termination::stopped);
  EXPECT_EQ(o.steps, 0);
  EXPECT_EQ(o.frames, 1);  // o_0 only
  EXPECT_DOUBLE_EQ(o.path_length, 0.0);
  EXPECT_EQ(l.gen->calls, 0);
  EXPECT_EQ(l.env->executions, 0);
}

TEST(Navigator, TheInitialScanTurnsInPlaceBeforeTheFirstDecisionWithoutSpendingOne) {
  Loop plain;
  plain.gen->nodes = {Loop::node(1, 1)};
  plain.options.step_limit = 1;
  const NavigationOutcome without = plain.run();

  Loop l;
  l.gen->nodes = {Loop::node(1, 1)};
  l.options.step_limit = 1;
  l.p.settings.task.initial_scan_deg = 360;
  l.p.settings.agent.yaw_rate_max_deg = 90;
  const NavigationOutcome o = l.run();
  // Three turns of 120 degrees at the start, then the one decision's flight.
  ASSERT_EQ(l.env->executions, 4);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR((l.env->targets[k] - Eigen::Vector3d(0, 0, 1)).norm(), 0.0, 1e-12) << "turn " << k << " moved";
    const double want = std::remainder((k + 1) * 2.0 * M_PI / 3.0, 2.0 * M_PI);
    EXPECT_NEAR(std::remainder(l.env->final_yaws[k] - want, 2.0 * M_PI), 0.0, 1e-9) << "turn " << k;
  }
  EXPECT_DOUBLE_EQ(l.env->targets[3].x(), 1.0);
  EXPECT_EQ(l.planner->calls, 1) << "the scan is not planned by the trajectory planner";
  EXPECT_EQ(o.steps, 1) << "no decision spent";
  EXPECT_EQ(o.frames, without.frames + 3);
  EXPECT_NEAR(o.path_length, without.path_length, 1e-12);
  // 360 degrees at 90 degrees/s: four seconds of flight more.
  EXPECT_NEAR(o.flight.flight_time - without.flight.flight_time, 4.0, 1e-9);

  Loop short_budget;  // a flight-time budget the scan spends ends the episode before any decision
  short_budget.gen->nodes = {Loop::node(1, 1)};
  short_budget.p.settings.task.initial_scan_deg = 360;
  short_budget.p.settings.agent.yaw_rate_max_deg = 90;
  short_budget.options.max_flight_time = 2.0;
  const NavigationOutcome b = short_budget.run();
  EXPECT_EQ(b.termination, Termination::step_limit);
  EXPECT_EQ(b.reason, "flight-time budget reached");
  EXPECT_EQ(b.steps, 0);
  EXPECT_EQ(short_budget.env->executions, 2) << "two 120-degree turns of 1.33 s pass the 2 s budget";
  EXPECT_EQ(short_budget.planner->calls, 0);

  Loop quarter;  // a quarter turn is one turn; the stop then sees the turned view at step 0
  quarter.gen->nodes = {Loop::node(1, 1)};
  quarter.stop->at = 0;
  quarter.p.settings.task.initial_scan_deg = 90;
  const NavigationOutcome q = quarter.run();
  EXPECT_EQ(q.termination, Termination::stopped);
  EXPECT_EQ(q.steps, 0);
  ASSERT_EQ(quarter.env->executions, 1);
  EXPECT_NEAR(quarter.env->final_yaws[0], M_PI / 2, 1e-9);
  EXPECT_NEAR(q.final_observation.pose.yaw(), M_PI / 2, 1e-9);
}

TEST(Navigator, NoActionNodesEndsTheEpisode) {
  Loop l;
  const NavigationOutcome o = l.run();
  EXPECT_EQ(o.termination, Termination::no_action_nodes);
  EXPECT_EQ(o.steps, 0);
  EXPECT_EQ(l.env->executions, 0);
}

TEST(Navigator, AnUnreachableNodeIsDroppedAndThePolicyChoosesAgain) {
  Loop l;
  l.gen->nodes = {Loop::node(1, 1.0), Loop::node(2, 5.0), Loop::node(3, 3.0)};
  l.planner->refuse = {{2, 0, 1}};  // the best node cannot be reached
  l.stop->at = 1;
  DecisionLog log;
  const NavigationOutcome o = l.run(&log);
  EXPECT_EQ(o.termination, Termination::stopped);
  ASSERT_EQ(l.env->targets.size(), 1u);
  EXPECT_DOUBLE_EQ(l.env->targets[0].x(), 3.0);  // the next best
  ASSERT_EQ(log.flown.size(), 1u);
  EXPECT_EQ(log.flown[0], 2);  // index among the nodes as generated
  EXPECT_EQ(log.offered[0], 3u);
  EXPECT_NEAR(o.path_length, 3.0, 1e-9);  // (0, 0, 1) -> (3, 0, 1)
}

TEST(Navigator, PlanningFailuresInARowEndTheEpisode) {
  Loop l;
  l.gen->nodes = {Loop::node(1, 1.0), Loop::node(2, 2.0)};
  l.planner->refuse = {{1, 0, 1}, {2, 0, 1}};
  l.options.max_planning_failures = 3;
  const NavigationOutcome o = l.run();
  EXPECT_EQ(o.termination, Termination::planning_failed);
  EXPECT_EQ(o.steps, 3);
  EXPECT_EQ(l.planner->calls, 6);  // both nodes tried at each of the 3 decisions
  EXPECT_NE(o.reason.find("no trajectory for 3 decisions"), std::string::npos) << o.reason;
}

TEST(Navigator, CollisionAndStepLimit) {
  Loop l;
  l.gen->nodes = {Loop::node(1, 1.0)};
  l.env->collide_on = 2;
  NavigationOutcome o = l.run();
  EXPECT_EQ(o.termination, Termination::collision);
  EXPECT_EQ(o.steps, 2);
  Loop m;
  m.gen->nodes = {Loop::node(1, 1.0)};
  m.options.step_limit = 4;
  o = m.run();
  EXPECT_EQ(o.termination, Termination::step_limit);
  EXPECT_EQ(o.steps, 4);
  EXPECT_EQ(m.env->executions, 4);
}

// A policy that plans a tour over every node and records what the loop gave it.
class TouringPolicy final : public SelectionPolicy {
 public:
  int select(const SelectionInput& in) override {
    velocities.push_back(in.velocity);
    tour.clear();
    for (const auto& n : *in.nodes) tour.push_back(n.viewpoint);
    return 0;
  }
  std::vector<Viewpoint> planned_tour() const override { return tour; }
  std::vector<Eigen::Vector3d> velocities;
  std::vector<Viewpoint> tour;
};

TEST(Navigator, ThePlannerChecksEveryFrameButTheLastAndMayTakeControlBack) {
  Loop l;
  l.gen->nodes = {Loop::node(4, 1)};
  l.options.step_limit = 3;
  l.env->frames_per_flight = 4;  // frames at 0.25, 0.5, 0.75 and 1 s of each 1 s flight
  const NavigationOutcome flown = l.run();
  EXPECT_EQ(flown.flight.interruptions, 0);
  EXPECT_EQ(l.planner->checks, 3 * 3) << "every frame but the last of each of 3 flights";
  EXPECT_EQ(flown.frames, 1 + 3 * 4);

  Loop cut;
  cut.gen->nodes = {Loop::node(4, 1)};
  cut.options.step_limit = 3;
  cut.env->frames_per_flight = 4;
  cut.planner->interrupt_after = 0.5;  // a new obstacle seen in the second frame of every flight
  const NavigationOutcome o = cut.run();
  EXPECT_EQ(o.flight.interruptions, 3);
  EXPECT_EQ(cut.planner->checks, 3 * 2);
  EXPECT_EQ(o.frames, 1 + 3 * 2) << "a flight ends at the frame that interrupted it";
  EXPECT_EQ(cut.planner->calls, 3) << "each interruption is followed by a new decision";
  // Half of each flight: 2 m of the 4 to the node, then 1 of the remaining 2, then 0.5 of 1.
  EXPECT_NEAR(flown.path_length, 4.0, 1e-9);
  EXPECT_NEAR(o.path_length, 3.5, 1e-9);
  EXPECT_NEAR(o.flight.flight_time, 3 * 0.5, 1e-9);
}

TEST(Navigator, FramesAnEnvironmentDidNotHandOnAreIntegratedAfterTheFlight) {
  Loop l;
  l.gen->nodes = {Loop::node(4, 1)};
  l.options.step_limit = 2;
  l.env->frames_per_flight = 3;
  l.env->hand_frames = false;
  l.planner->interrupt_after = 0.0;  // would interrupt at once, if asked
  const NavigationOutcome o = l.run();
  EXPECT_EQ(o.frames, 1 + 2 * 3);
  EXPECT_EQ(l.planner->checks, 0);
  EXPECT_EQ(o.flight.interruptions, 0);
}

TEST(Navigator, PoliciesSeeTheVelocityAndObserversTheirTour) {
  Loop l;
  l.gen->nodes = {Loop::node(1, 1.0), Loop::node(2, 0.5), Loop::node(3, 0.2)};
  auto policy = std::make_unique<TouringPolicy>();
  TouringPolicy* tp = policy.get();
  l.p.selection_policy = std::move(policy);
  l.options.step_limit = 3;
  DecisionLog log;
  l.run(&log);
  // The velocity the last flight ended with is the next decision's start state.
  ASSERT_EQ(tp->velocities.size(), 3u);
  EXPECT_EQ(tp->velocities[0], Eigen::Vector3d::Zero());
  EXPECT_EQ(tp->velocities[1], Eigen::Vector3d(0.5, 0, 0));
  EXPECT_EQ(tp->velocities[2], Eigen::Vector3d(1.0, 0, 0));
  EXPECT_EQ(log.tours, (std::vector<size_t>{3, 3, 3}));
  // A policy without a plan reports an empty one.
  Loop m;
  m.gen->nodes = {Loop::node(1, 1.0)};
  m.options.step_limit = 2;
  DecisionLog plain;
  m.run(&plain);
  EXPECT_EQ(plain.tours, (std::vector<size_t>{0, 0}));
}

TEST(Navigator, WithoutPerceptionStagesThereIsNoMemory) {
  Loop l;
  l.gen->nodes = {Loop::node(1, 1.0)};
  l.stop->at = 1;
  DecisionLog log;
  const NavigationOutcome o = l.run(&log);
  EXPECT_FALSE(l.gen->saw_memory);
  EXPECT_FALSE(l.stop->saw_memory);
  EXPECT_TRUE(log.memory_objects.empty());
  EXPECT_EQ(o.object_nodes, 0);
  EXPECT_EQ(l.env->rgb_stride, 0);  // colour only on the decision frames
}

// A detector in the pipeline makes the loop build the memory graph every decision and hand
// it to generators and the stop; the matcher turns the goal-like object into a suspect.
TEST(Navigator, PerceptionFeedsTheMemoryAndShortcutSuspects) {
  Loop l;
  l.gen->nodes = {Loop::node(0, 1.0)};  // turn in place: every frame sees the object at one place
  l.stop->at = 2;
  FixedDetector* detector = add_chair_perception(l, -1, 100);
  DecisionLog log;
  const NavigationOutcome o = l.run(&log);
  EXPECT_EQ(o.termination, Termination::stopped);
  EXPECT_EQ(detector->goal_calls, 1);  // I_g went through the same detector once
  EXPECT_TRUE(l.gen->saw_memory);
  EXPECT_TRUE(l.stop->saw_memory);
  EXPECT_EQ(l.env->rgb_stride, l.p.settings.memory.frame_stride);  // colour where perception looks
  ASSERT_EQ(log.memory_objects.size(), 3u);  // decisions 0, 1 and the stopping one
  EXPECT_EQ(o.object_nodes, 1);
  EXPECT_EQ(o.observation_nodes, 1);
  EXPECT_EQ(o.shortcut_triggers, 3);
  ASSERT_EQ(l.gen->last_suspects.size(), 1u);  // identical features: similarity 1
  EXPECT_NEAR(l.gen->last_suspects[0].similarity, 1.0, 1e-9);
}

// Nothing left to explore and no stop: the stop's last resort is flown to (its inspection
// nodes only, at the next decisions) and the loop stops when the flight ends on one. Without a
// last resort the episode ends with no action nodes; when its node cannot be reached, on the
// planning failures.
TEST(Navigator, WithNothingLeftTheLastResortIsFlownToAndStoppedAt) {
  auto loop = [](int resort, bool reachable) {
    auto l = std::make_unique<Loop>();
    auto gen = std::make_unique<ExploreThenInspect>();
    l->p.node_generators.clear();
    l->p.node_generators.emplace_back("explore", std::move(gen));
    add_chair_perception(*l);
    l->p.settings.shortcut.recognition_trigger = false;  // only the last resort makes a suspect
    l->p.settings.shortcut.match_trigger = false;
    l->stop->resort.object_node = resort;
    l->stop->resort.reason = "chair #0";
    if (!reachable) l->planner->refuse = {Eigen::Vector3d(0, 3, 1)};
    return l;
  };
  {
    auto l = loop(0, true);
    const NavigationOutcome o = l->run();
    EXPECT_EQ(o.termination, Termination::stopped);
    EXPECT_EQ(o.reason, "last resort: chair #0");
    EXPECT_EQ(l->stop->last_resort_calls, 1);
    EXPECT_TRUE(l->stop->saw_memory);
    ASSERT_EQ(l->env->executions, 3);  // two exploration nodes, then the inspection node
    EXPECT_NEAR((l->env->targets[2] - Eigen::Vector3d(0, 3, 1)).norm(), 0.0, 1e-9);  // the inspection node
  }
  {
    auto l = loop(-1, true);
    const NavigationOutcome o = l->run();
    EXPECT_EQ(o.termination, Termination::no_action_nodes);
    EXPECT_EQ(o.reason, "no action nodes left");
    EXPECT_EQ(l->stop->last_resort_calls, 1);
    EXPECT_EQ(l->env->executions, 2);
  }
  {
    auto l = loop(-1, true);  // a view as the last resort: observation node 0, at the start
    l->stop->resort.observation_node = 0;
    l->stop->resort.reason = "view #0";
    const NavigationOutcome o = l->run();
    EXPECT_EQ(o.termination, Termination::stopped);
    EXPECT_EQ(o.reason, "last resort: view #0");
    ASSERT_EQ(l->env->executions, 3);
    EXPECT_NEAR((l->env->targets[2] - Eigen::Vector3d(0, 0, 1)).norm(), 0.0, 1e-9);
  }
  {
    auto l = loop(0, false);  // its node is offered, the planner finds no way there
    const NavigationOutcome o = l->run();
    EXPECT_EQ(o.termination, Termination::planning_failed);
    EXPECT_EQ(l->env->executions, 2);
  }
}

// A suspect counts an inspection only when a flight ends on its inspection viewpoint or within
// task.success_distance of its box: a planner that flies part of the way per decision (1 m legs
// to a node 3 m away, the box about 3 m from each) keeps it on the way, and the two inspections
// (max_inspections) are the two flights that end there. With the whole room within reach,
// every leg counts.
TEST(Navigator, ASuspectIsInspectedWhenAFlightEndsWhereTheStopCouldFire) {
  auto run = [](double reach) {
    Loop l;
    auto gen = std::make_unique<ExploreThenInspect>();
    gen->explore_calls = 0;
    l.p.node_generators.clear();
    l.p.node_generators.emplace_back("inspect", std::move(gen));
    add_chair_perception(l, 2, 100);  // I_g and o_0: one object node
    l.p.settings.shortcut.max_inspections = 2;
    l.p.settings.task.success_distance = reach;
    l.planner->max_leg = 1.0;
    const NavigationOutcome o = l.run();
    EXPECT_EQ(o.termination, Termination::no_action_nodes);
    EXPECT_EQ(o.object_nodes, 1);
    return l.env->targets;
  };
  const auto legs = run(1.5);
  ASSERT_EQ(legs.size(), 4u);  // three legs to the viewpoint, one more flight there
  EXPECT_NEAR((legs[2] - Eigen::Vector3d(0, 3, 1)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((legs[3] - Eigen::Vector3d(0, 3, 1)).norm(), 0.0, 1e-9);
  EXPECT_EQ(run(100.0).size(), 2u);
}

}  // namespace

// The one success rule (paper, "Evaluation Metrics"), judged with a hand-built ground truth:
// near enough, the goal in view and stopped, all three; the evaluator's record agrees with it.
#include <gtest/gtest.h>

#include <cmath>

#include "qnav/error.hpp"
#include "qnav/evaluation/evaluator.hpp"
#include "qnav/evaluation/success.hpp"
#include "qnav/ground_truth.hpp"
#include "stub_ground_truth.hpp"

using namespace qnav;

namespace {

constexpr int kGoal = 7;
constexpr double kSuccessDistance = 1.5;

// One goal instance, a 1 m cube at the origin; the test sets how many of its pixels a pose sees.
class OneInstanceTruth final : public test::StubGroundTruth {
 public:
  OneInstanceTruth() {
    ObjectInstance cube;
    cube.id = kGoal;
    cube.category = "chair";
    cube.box = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1));
    objects.push_back(cube);
    goal = kGoal;
  }
};

// A pose `d` metres in front of the cube's +x face, looking at it.
Pose at_distance(double d) { return Pose::from_position_yaw(Eigen::Vector3d(1.0 + d, 0.5, 0.5), M_PI); }

TEST(Success, StoppedNearButGoalNotVisibleFails) {
  OneInstanceTruth truth;
  truth.pixels = 12;
  const SuccessJudgement j = judge_success(truth, kGoal, at_distance(1.4), true, kSuccessDistance);
  EXPECT_FALSE(j.success);
  EXPECT_NEAR(j.distance, 1.4, 1e-12);
  EXPECT_EQ(j.visible_pixels, 12);
  EXPECT_EQ(j.reason, "goal not in view (12 of 150 pixels)");
}

TEST(Success, VisibleButTooFarFails) {
  OneInstanceTruth truth;
  truth.pixels = 400;
  const SuccessJudgement j = judge_success(truth, kGoal, at_distance(1.6), true, kSuccessDistance);
  EXPECT_FALSE(j.success);
  EXPECT_NEAR(j.distance, 1.6, 1e-12);
  EXPECT_EQ(j.reason, "goal 1.60 m away (success within 1.50 m)");
}

TEST(Success, VisibleNearAndStoppedSucceeds) {
  OneInstanceTruth truth;
  truth.pixels = 400;
  const SuccessJudgement j = judge_success(truth, kGoal, at_distance(1.4), true, kSuccessDistance);
  EXPECT_TRUE(j.success);
  EXPECT_EQ(j.visible_pixels, 400);
  EXPECT_EQ(j.reason, "stopped 1.40 m from the goal with 400 goal pixels in view");
  truth.pixels = 150;  // the threshold itself counts as in view
  EXPECT_TRUE(judge_success(truth, kGoal, at_distance(1.5), true, kSuccessDistance).success);
}

TEST(Success, VisibleNearButNotStoppedFails) {
  OneInstanceTruth truth;
  truth.pixels = 400;
  const SuccessJudgement j = judge_success(truth, kGoal, at_distance(1.4), false, kSuccessDistance);
  EXPECT_FALSE(j.success);
  EXPECT_EQ(j.reason, "not stopped");
  truth.pixels = 0;
  EXPECT_EQ(judge_success(truth, kGoal, at_distance(2.0), false, kSuccessDistance).reason,
            "goal 2.00 m away (success within 1.50 m); goal not in view (0 of 150 pixels); not stopped");
}

TEST(Success, AnUnknownGoalInstanceIsAnError) {
  OneInstanceTruth truth;
  EXPECT_THROW(judge_success(truth, kGoal + 1, at_distance(1.0), true, kSuccessDistance), Error);
}

// The evaluator's record: only a stop counts, a step limit at a success pose does not.
TEST(Success, TheEvaluatorRecordsTheSameJudgement) {
  OneInstanceTruth truth;
  truth.pixels = 400;
  Episode episode;
  episode.episode_id = "test_easy_000";
  episode.goal_object_id = kGoal;
  episode.geodesic_distance = 3.0;
  NavigationOutcome outcome;
  outcome.final_observation.pose = at_distance(1.4);
  outcome.path_length = 4.0;

  outcome.termination = Termination::step_limit;
  const EpisodeRecord timed_out = judge_episode(episode, outcome, truth, kSuccessDistance);
  EXPECT_FALSE(timed_out.success);
  EXPECT_FALSE(timed_out.stopped);
  EXPECT_DOUBLE_EQ(timed_out.spl, 0.0);
  EXPECT_NEAR(timed_out.final_distance, 1.4, 1e-12);
  EXPECT_EQ(timed_out.final_visible_pixels, 400);

  outcome.termination = Termination::stopped;
  const EpisodeRecord stopped = judge_episode(episode, outcome, truth, kSuccessDistance);
  EXPECT_TRUE(stopped.success);
  EXPECT_DOUBLE_EQ(stopped.spl, 3.0 / 4.0);

  truth.pixels = 10;
  EXPECT_FALSE(judge_episode(episode, outcome, truth, kSuccessDistance).success);
}

}  // namespace

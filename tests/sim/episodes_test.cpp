// Episode generation through the plugin registry (apartment environment of configs/benchmark.yaml): bins, L, goal images, starts, determinism.
#include <gtest/gtest.h>

#include "../test_util.hpp"

#include <stdlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include "qnav/config/config.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/image_io.hpp"
#include "qnav/planning/grid_search.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/sim/sim_environment.hpp"
#include "qnav/stages/environment.hpp"

namespace qnav {
namespace {

namespace fs = std::filesystem;

constexpr double kSuccessDistance = 1.5;  // task.success_distance of base.yaml
constexpr double kBodyRadius = 0.2;       // agent.body_radius of base.yaml
constexpr int kPerDifficulty = 2;

std::string slurp(const fs::path& f) { return qnav::test::read_file(f); }

// The benchmark's apartment environment with one test scene, built through the registry, and
// the episodes it generates; once per process (the scene, its true map and goal regions cost
// several seconds).
struct Generated {
  qnav::test::TempDir scratch;  // removed when the process ends
  fs::path root = scratch.path();
  PluginRegistry registry{{QNAV_BUILD_PLUGIN_DIR}};
  Config config;
  Settings settings;
  std::unique_ptr<Environment> env;
  DatasetRequest request;
  std::vector<Episode> episodes;

  Generated() {
    const std::string yaml = "defaults: [" + std::string(QNAV_SOURCE_DIR) +
                             "/configs/benchmark.yaml]\n"
                             "pipeline:\n"
                             "  environment:\n"
                             "    test_scenes: 1\n"
                             "    scene_dir: ''\n";
    config = Config::parse(yaml, "episodes_test.yaml", root);
    settings = Settings::from_config(config);
    env = registry.create<Environment>(config.stage("pipeline.environment"), settings);
    request.split = "test";
    request.episodes_per_difficulty = kPerDifficulty;
    request.output_dir = root / "first";
    request.seed = 0;
    episodes = env->generate_episodes(request);
  }
  ~Generated() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
  sim::SimEnvironment& sim() const { return dynamic_cast<sim::SimEnvironment&>(*env); }
};

Generated& generated() {
  static Generated g;
  return g;
}

TEST(Episodes, ConfigComposesTheBenchmarkEnvironment) {
  const Generated& g = generated();
  EXPECT_EQ(g.env->dataset_name(), "apartment");
  EXPECT_NE(dynamic_cast<const sim::SimEnvironment*>(g.env.get()), nullptr);
  EXPECT_EQ(g.config.at("pipeline.environment.test_scenes").as<int>(), 1);
  EXPECT_EQ(g.config.at("pipeline.environment.type").as<std::string>(), "apartment");
  EXPECT_DOUBLE_EQ(g.settings.task.success_distance, kSuccessDistance);
  EXPECT_DOUBLE_EQ(g.settings.agent.body_radius, kBodyRadius);
}

TEST(Episodes, DifficultyBinsAndPathLengths) {
  const Generated& g = generated();
  ASSERT_FALSE(g.episodes.empty());
  int count[3] = {0, 0, 0};
  std::set<std::string> ids;
  for (const Episode& e : g.episodes) {
    SCOPED_TRACE(e.episode_id);
    EXPECT_TRUE(ids.insert(e.episode_id).second) << "duplicate id";
    EXPECT_EQ(e.scene_id, "apartment_test_000");
    ++count[static_cast<int>(e.difficulty)];
    const double d = e.euclidean_distance;
    switch (e.difficulty) {
      case Difficulty::easy: EXPECT_GE(d, 1.5); EXPECT_LT(d, 4.5); break;
      case Difficulty::medium: EXPECT_GE(d, 4.5); EXPECT_LT(d, 7.0); break;
      case Difficulty::hard: EXPECT_GT(d, 7.0); break;
    }
    ASSERT_TRUE(std::isfinite(e.geodesic_distance));
    EXPECT_GT(e.geodesic_distance, 0.0);
    // Any path ends within the success radius of the goal box, so it is at least the start's
    // distance to the box minus that radius. (The Euclidean distance is to the box centre:
    // L >= euclidean - 1.5 - half the box diagonal, which is what a large goal allows.)
    g.env->reset(e);
    const GroundTruth& truth = *g.env->ground_truth();
    const ObjectInstance* goal = truth.instance(e.goal_object_id);
    ASSERT_NE(goal, nullptr);
    EXPECT_NEAR(d, (e.start.position - goal->box.center()).norm(), 1e-6);
    EXPECT_GE(e.geodesic_distance, goal->box.exteriorDistance(e.start.position) - kSuccessDistance - 1e-6);
    EXPECT_GE(e.geodesic_distance, d - kSuccessDistance - 0.5 * goal->box.sizes().norm() - 1e-6);
    EXPECT_EQ(e.object_category, goal->category);
  }
  // The request asked for two per difficulty; one scene may not fit every hard episode, but
  // easy and medium must be full, hard present, and no bin may overflow.
  EXPECT_EQ(count[0], kPerDifficulty);
  EXPECT_EQ(count[1], kPerDifficulty);
  EXPECT_GE(count[2], 1);
  EXPECT_LE(count[2], kPerDifficulty);
}

TEST(Episodes, GoalImagesShowTheGoal) {
  Generated& g = generated();
  const CameraModel cam = g.settings.camera.model();
  for (const Episode& e : g.episodes) {
    SCOPED_TRACE(e.episode_id);
    const fs::path image = g.request.output_dir / e.goal_image;
    ASSERT_TRUE(fs::exists(image));
    const ImageRGB rgb = read_image_rgb(image);
    EXPECT_EQ(rgb.width, cam.width);
    EXPECT_EQ(rgb.height, cam.height);
    g.env->reset(e);
    const GroundTruth& truth = *g.env->ground_truth();
    EXPECT_EQ(truth.goal_instance(), e.goal_object_id);
    const int visible = truth.visible_pixels(e.goal_object_id, e.goal_camera_pose);
    EXPECT_GE(visible, 0.02 * cam.width * cam.height);
    // The goal camera is level and looks at the goal from 0.8-2.5 m.
    const ObjectInstance* goal = truth.instance(e.goal_object_id);
    ASSERT_NE(goal, nullptr);
    const Eigen::Vector3d dxy = goal->box.center() - e.goal_camera_pose.position;
    EXPECT_GE(std::hypot(dxy.x(), dxy.y()), 0.8 - 1e-6);
    EXPECT_LE(std::hypot(dxy.x(), dxy.y()), 2.5 + 1e-6);
    EXPECT_NEAR(std::remainder(e.goal_camera_pose.yaw() - std::atan2(dxy.y(), dxy.x()), 2 * M_PI), 0.0, 1e-6);
    // The saved image is what the camera sees there: mostly not black.
    int lit = 0;
    for (size_t i = 0; i < rgb.data.size(); i += 3) lit += rgb.data[i] + rgb.data[i + 1] + rgb.data[i + 2] > 0;
    EXPECT_GT(lit, cam.width * cam.height / 2);
  }
}

TEST(Episodes, StartsAreCollisionFreeAndAtFlyingHeight) {
  Generated& g = generated();
  for (const Episode& e : g.episodes) {
    SCOPED_TRACE(e.episode_id);
    g.env->reset(e);
    const GroundTruth& truth = *g.env->ground_truth();
    EXPECT_GE(truth.clearance(e.start.position), kBodyRadius);
    const double floor_z = g.sim().current().scene->floor_z;
    const double h = e.start.position.z() - floor_z;
    EXPECT_GE(h, 0.5 - 1e-9);
    EXPECT_LE(h, 2.0 + 1e-9);
    // Level start rotation (random yaw only).
    const Eigen::Vector3d up = e.start.orientation * Eigen::Vector3d::UnitZ();
    EXPECT_NEAR(up.z(), 1.0, 1e-9);
    // The true optimal path leads from the start to a success pose, no longer than L.
    const std::vector<Eigen::Vector3d> path = truth.optimal_path(e.start.position);
    ASSERT_GE(path.size(), 2u);
    EXPECT_LT((path.front() - e.start.position).norm(), 1e-9);
    EXPECT_LE(truth.distance_to_instance(e.goal_object_id, path.back()), kSuccessDistance + 1e-6);
    EXPECT_LE(polyline_length(path), e.geodesic_distance + 0.2);
    EXPECT_GE(polyline_length(path), (path.back() - path.front()).norm() - 1e-9);
  }
}

TEST(Episodes, SameRequestGivesTheSameEpisodes) {
  Generated& g = generated();
  DatasetRequest again = g.request;
  again.output_dir = g.root / "second";
  const std::vector<Episode> second = g.env->generate_episodes(again);
  ASSERT_EQ(second.size(), g.episodes.size());
  for (size_t i = 0; i < second.size(); ++i) {
    const Episode &a = g.episodes[i], &b = second[i];
    SCOPED_TRACE(a.episode_id);
    EXPECT_EQ(b.episode_id, a.episode_id);
    EXPECT_EQ(b.scene_id, a.scene_id);
    EXPECT_EQ(b.goal_object_id, a.goal_object_id);
    EXPECT_EQ(b.difficulty, a.difficulty);
    EXPECT_EQ(b.start.position, a.start.position);
    EXPECT_EQ(b.start.orientation.coeffs(), a.start.orientation.coeffs());
    EXPECT_EQ(b.goal_camera_pose.position, a.goal_camera_pose.position);
    EXPECT_EQ(b.geodesic_distance, a.geodesic_distance);
    EXPECT_EQ(b.euclidean_distance, a.euclidean_distance);
    EXPECT_EQ(slurp(again.output_dir / b.goal_image), slurp(g.request.output_dir / a.goal_image));
  }
  // Another seed gives other episodes.
  DatasetRequest other = g.request;
  other.seed = 1;
  other.output_dir = g.root / "other";
  const std::vector<Episode> third = g.env->generate_episodes(other);
  ASSERT_FALSE(third.empty());
  bool differs = third.size() != g.episodes.size();
  for (size_t i = 0; !differs && i < third.size(); ++i) differs = third[i].start.position != g.episodes[i].start.position;
  EXPECT_TRUE(differs);
}

// Hover at the episode's start and turn a quarter turn in 2 s: 20 frames at camera.rate_hz = 10.
Trajectory quarter_turn(const Episode& ep) {
  Trajectory turn;
  for (int k = 0; k <= 20; ++k) {
    TrajectorySample s;
    s.t = 0.1 * k;
    s.position = ep.start.position;
    s.yaw = ep.start.yaw() + (M_PI / 2) * k / 20.0;
    s.yaw_rate = (M_PI / 2) / 2.0;
    turn.samples.push_back(s);
  }
  return turn;
}

// set_rgb_stride: frames a navigation loop does not look at may go without colour; every frame
// keeps its depth and pose, the last frame of a flight always has RGB, and the frames that
// have RGB are the very images of a full-colour run.
TEST(Episodes, RgbStrideLeavesOutColourOnlyWhereAsked) {
  Generated& g = generated();
  ASSERT_FALSE(g.episodes.empty());
  sim::SimEnvironment& env = g.sim();
  const Episode& ep = g.episodes.front();
  const Trajectory turn = quarter_turn(ep);
  auto fly = [&](int stride) {
    env.set_rgb_stride(stride);
    env.reset(ep);
    ExecutionResult r = env.execute(turn);
    env.set_rgb_stride(1);
    return r;
  };
  const ExecutionResult all = fly(1), none = fly(0), third = fly(3);
  ASSERT_FALSE(all.collided);
  ASSERT_GE(all.frames.size(), 10u);
  ASSERT_EQ(none.frames.size(), all.frames.size());
  ASSERT_EQ(third.frames.size(), all.frames.size());
  for (size_t i = 0; i < all.frames.size(); ++i) {
    const bool last = i + 1 == all.frames.size();
    ASSERT_EQ(all.frames[i].rgb.data.size(), 256u * 256u * 3u) << "frame " << i;
    for (const ExecutionResult* r : {&none, &third}) {
      const Observation& o = r->frames[i];
      EXPECT_EQ(o.depth.data, all.frames[i].depth.data) << "frame " << i;  // no NaN in a noise-free render
      EXPECT_EQ(o.pose.position, all.frames[i].pose.position) << "frame " << i;
      const bool coloured = last || (r == &third && (i + 1) % 3 == 0);
      if (coloured) EXPECT_EQ(o.rgb.data, all.frames[i].rgb.data) << "frame " << i;
      else EXPECT_TRUE(o.rgb.data.empty()) << "frame " << i;
    }
  }
}

// A frame handler that takes control back mid-flight (the loop's in-flight replanning): the
// flight ends at that frame with the very state and images of the uninterrupted flight there,
// and that frame, now the decision frame, has colour even where the stride left it out.
TEST(Episodes, AnInterruptedExecutionEndsAtThatFrameWithTheSameState) {
  Generated& g = generated();
  ASSERT_FALSE(g.episodes.empty());
  sim::SimEnvironment& env = g.sim();
  const Episode& ep = g.episodes.front();
  const Trajectory turn = quarter_turn(ep);
  env.set_rgb_stride(1);
  env.reset(ep);
  const ExecutionResult all = env.execute(turn);
  ASSERT_GE(all.frames.size(), 10u);
  env.set_rgb_stride(0);
  env.reset(ep);
  std::vector<int> indices;
  const ExecutionResult cut = env.execute(turn, [&](const FlightFrame& f) {
    indices.push_back(f.index);
    EXPECT_FALSE(f.last);
    EXPECT_NEAR(f.elapsed, 0.1 * (f.index + 1), 1e-6);
    return f.index < 5;
  });
  env.set_rgb_stride(1);
  EXPECT_TRUE(cut.interrupted);
  EXPECT_FALSE(all.interrupted);
  ASSERT_EQ(cut.frames.size(), 6u);
  EXPECT_EQ(indices, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  for (size_t i = 0; i < cut.frames.size(); ++i) {
    EXPECT_EQ(cut.frames[i].pose.position, all.frames[i].pose.position) << i;
    EXPECT_EQ(cut.frames[i].depth.data, all.frames[i].depth.data) << i;
  }
  EXPECT_EQ(cut.frames.back().rgb.data, all.frames[5].rgb.data) << "the decision frame is rendered in colour";
  EXPECT_TRUE(cut.frames[2].rgb.data.empty());
  EXPECT_NEAR(cut.duration, 0.6, 1e-6);
  EXPECT_GT(std::abs(cut.yaw_rate), 0.1) << "handed back mid-turn";
}

// Every simulator environment (apartment, scene_file) takes these declarations: the keys that
// only say how fast frames are made stay out of a dataset's record, the others are in it.
TEST(SimParameters, OnlyTheSpeedKeysStayOutOfTheDatasetRecord) {
  std::set<std::string> outside;
  for (const ParamSpec& p : sim::sim_parameters())
    if (!p.in_dataset_record) outside.insert(p.name);
  EXPECT_EQ(outside, (std::set<std::string>{"render_threads", "scene_cache", "rays"}));
}

}  // namespace
}  // namespace qnav

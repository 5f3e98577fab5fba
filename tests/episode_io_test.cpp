// Episode datasets: round trip, clear errors for malformed files, the fingerprint, and the check
// that a dataset was made with the config's episode-shaping settings.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>

#include "qnav/config/settings.hpp"
#include "qnav/dataset_check.hpp"
#include "qnav/episode_io.hpp"
#include "qnav/error.hpp"
#include "test_util.hpp"

using namespace qnav;

namespace {

TEST(EpisodeIo, RoundTrip) {
  test::TempDir d;
  Dataset ds;
  ds.name = "apartment";
  ds.split = "test";
  ds.seed = 3;
  Episode e;
  e.episode_id = "test_easy_000";
  e.scene_id = "apartment_test_000";
  e.start = Pose::from_position_yaw(Eigen::Vector3d(1, 2, 1.5), 0.7);
  e.goal_object_id = 4;
  e.object_category = "chair";
  e.geodesic_distance = 3.5;
  e.euclidean_distance = 3.0;
  e.difficulty = Difficulty::easy;
  e.goal_image = "goal_images/test_easy_000.png";
  e.goal_camera_pose = Pose::from_position_yaw(Eigen::Vector3d(3, 2, 1.0), -1.0);
  ds.episodes.push_back(e);
  write_dataset(d.path(), ds);
  const Dataset back = read_dataset(d.path());
  ASSERT_EQ(back.episodes.size(), 1u);
  const Episode& b = back.episodes[0];
  EXPECT_EQ(b.episode_id, e.episode_id);
  EXPECT_EQ(b.goal_object_id, 4);
  EXPECT_EQ(b.difficulty, Difficulty::easy);
  EXPECT_NEAR(b.start.yaw(), 0.7, 1e-9);
  EXPECT_NEAR((b.start.position - e.start.position).norm(), 0.0, 1e-12);
  EXPECT_NEAR(b.goal_camera_pose.yaw(), -1.0, 1e-9);
  EXPECT_EQ(back.seed, 3u);
}

TEST(EpisodeIo, ErrorsNameFileAndField) {
  test::TempDir d;
  std::ofstream(d.path() / "episodes.json")
      << R"({"dataset": "a", "split": "test", "episodes": [{"episode_id": "x", "scene_id": "s"}]})";
  try {
    read_dataset(d.path());
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("episodes.json: episodes[0]: missing field 'start_position'"), std::string::npos) << m;
  }
  std::ofstream(d.path() / "episodes.json") << "{ not json";
  EXPECT_THROW(read_dataset(d.path()), Error);
  test::TempDir empty;
  try {
    read_dataset(empty.path());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("qnav dataset"), std::string::npos) << e.what();
  }
}

TEST(EpisodeIo, DifficultyBins) {
  Difficulty d;
  EXPECT_FALSE(difficulty_of(1.0, d));
  ASSERT_TRUE(difficulty_of(1.5, d));
  EXPECT_EQ(d, Difficulty::easy);
  ASSERT_TRUE(difficulty_of(4.49, d));
  EXPECT_EQ(d, Difficulty::easy);
  ASSERT_TRUE(difficulty_of(4.5, d));
  EXPECT_EQ(d, Difficulty::medium);
  ASSERT_TRUE(difficulty_of(7.01, d));
  EXPECT_EQ(d, Difficulty::hard);
  EXPECT_THROW(difficulty_from_string("extreme"), Error);
}

// A dataset as `qnav dataset` writes it for `settings`.
Dataset made_with(const Settings& settings) {
  Dataset ds;
  ds.name = "apartment";
  ds.split = "test";
  ds.seed = static_cast<std::uint64_t>(settings.seed);
  ds.environment_config = "type: apartment\n";
  ds.episodes_per_difficulty = settings.dataset.episodes_per_difficulty;
  ds.episode_settings = episode_settings(settings);
  Episode e;
  e.episode_id = "test_easy_000";
  e.scene_id = "apartment_test_000";
  e.start = Pose::from_position_yaw(Eigen::Vector3d(1, 2, 1.5), 0.7);
  e.goal_object_id = 4;
  e.goal_image = "goal_images/test_easy_000.png";
  e.goal_camera_pose = Pose::from_position_yaw(Eigen::Vector3d(3, 2, 1.0), -1.0);
  ds.episodes.push_back(e);
  return ds;
}

TEST(EpisodeIo, EpisodeSettingsAndTheFingerprintSurviveAWriteAndARead) {
  test::TempDir d;
  const Dataset ds = made_with(Settings{});
  write_dataset(d.path(), ds);
  const Dataset back = read_dataset(d.path());
  EXPECT_EQ(back.episode_settings, ds.episode_settings);
  EXPECT_EQ(back.episode_settings.at("camera.width"), 256.0);
  EXPECT_EQ(dataset_fingerprint(back), dataset_fingerprint(ds));
  EXPECT_EQ(dataset_fingerprint(back).size(), 16u);
}

TEST(EpisodeIo, TheFingerprintChangesWithEveryEpisodeAndSetting) {
  const Dataset ds = made_with(Settings{});
  const std::string base = dataset_fingerprint(ds);
  Dataset other = ds;
  other.episodes[0].goal_object_id = 5;
  EXPECT_NE(dataset_fingerprint(other), base);
  other = ds;
  other.episodes[0].goal_image = "goal_images/other.png";
  EXPECT_NE(dataset_fingerprint(other), base);
  other = ds;
  other.episodes[0].start.position.x() += 0.01;
  EXPECT_NE(dataset_fingerprint(other), base);
  other = ds;
  other.episode_settings["agent.body_radius"] = 0.25;
  EXPECT_NE(dataset_fingerprint(other), base);
  other = ds;
  other.seed = 1;
  EXPECT_NE(dataset_fingerprint(other), base);
}

TEST(DatasetCheck, EverySettingThatShapesEpisodesIsRecorded) {
  const auto keys = episode_settings(Settings{});
  for (const char* key : {"camera.width", "camera.height", "camera.hfov_deg", "camera.vfov_deg", "camera.min_depth",
                          "camera.max_depth", "agent.body_radius", "map.resolution", "task.success_distance"})
    EXPECT_EQ(keys.count(key), 1u) << key;
  // Observation-only settings do not shape a goal image or an episode.
  EXPECT_EQ(keys.count("camera.depth_noise_std"), 0u);
  EXPECT_EQ(keys.count("camera.rate_hz"), 0u);
}

TEST(DatasetCheck, TheSameSettingsMatch) {
  const Settings s;
  EXPECT_TRUE(dataset_mismatches(made_with(s), s, "type: apartment\n").empty());
  EXPECT_EQ(dataset_mismatch_message("data/apartment/test", "c.yaml", {}), "");
}

TEST(DatasetCheck, EachShapingSettingIsChecked) {
  const Settings generated;
  const Dataset ds = made_with(generated);
  auto differing = [&](const std::function<void(Settings&)>& change) {
    Settings s = generated;
    change(s);
    const auto m = dataset_mismatches(ds, s, "type: apartment\n");
    return m.size() == 1 ? m[0].key : "(" + std::to_string(m.size()) + " mismatches)";
  };
  EXPECT_EQ(differing([](Settings& s) { s.camera.width = 128; }), "camera.width");
  EXPECT_EQ(differing([](Settings& s) { s.camera.height = 128; }), "camera.height");
  EXPECT_EQ(differing([](Settings& s) { s.camera.hfov_deg = 60; }), "camera.hfov_deg");
  EXPECT_EQ(differing([](Settings& s) { s.camera.vfov_deg = 60; }), "camera.vfov_deg");
  EXPECT_EQ(differing([](Settings& s) { s.camera.min_depth = 0.2; }), "camera.min_depth");
  EXPECT_EQ(differing([](Settings& s) { s.camera.max_depth = 5; }), "camera.max_depth");
  EXPECT_EQ(differing([](Settings& s) { s.agent.body_radius = 0.25; }), "agent.body_radius");
  EXPECT_EQ(differing([](Settings& s) { s.map.resolution = 0.05; }), "map.resolution");
  EXPECT_EQ(differing([](Settings& s) { s.task.success_distance = 1.0; }), "task.success_distance");
  EXPECT_EQ(differing([](Settings& s) { s.seed = 3; }), "seed");
  EXPECT_EQ(differing([](Settings& s) { s.dataset.episodes_per_difficulty = 5; }), "dataset.episodes_per_difficulty");
  // Settings that only touch a run's observations or its agent's flight do not.
  EXPECT_EQ(differing([](Settings& s) { s.camera.depth_noise_std = 0.05; }), "(0 mismatches)");
  EXPECT_EQ(differing([](Settings& s) { s.camera.rate_hz = 20; }), "(0 mismatches)");
  EXPECT_EQ(differing([](Settings& s) { s.task.step_limit = 10; }), "(0 mismatches)");
}

TEST(DatasetCheck, TheMessageNamesTheKeyBothValuesAndHowToRegenerate) {
  const Dataset ds = made_with(Settings{});
  Settings s;
  s.task.success_distance = 1.0;
  s.map.resolution = 0.05;
  const std::string m =
      dataset_mismatch_message("data/apartment/test", "c.yaml", dataset_mismatches(ds, s, "type: apartment\n"));
  EXPECT_NE(m.find("data/apartment/test/episodes.json: generated with other settings than c.yaml"),
            std::string::npos) << m;
  EXPECT_NE(m.find("map.resolution is 0.1 in the dataset but 0.05 in the config"), std::string::npos) << m;
  EXPECT_NE(m.find("task.success_distance is 1.5 in the dataset but 1 in the config"), std::string::npos) << m;
  EXPECT_NE(m.find("regenerate it with 'qnav dataset c.yaml --force'"), std::string::npos) << m;
}

TEST(DatasetCheck, AnotherEnvironmentConfigIsShownOnOneLine) {
  const Settings s;
  const auto m = dataset_mismatches(made_with(s), s, "type: apartment\nscenes: 3\n");
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].key, "pipeline.environment");
  EXPECT_EQ(m[0].dataset_value, "{type: apartment}");
  EXPECT_EQ(m[0].config_value, "{type: apartment, scenes: 3}");
}

TEST(DatasetCheck, KeysThatOnlySayHowFastFramesAreMadeAreNotPartOfTheRecord) {
  const Settings s;
  // As an environment plugin declares them.
  const ParamList params = {param<int>("render_threads", 2, "threads").outside_dataset_record(),
                            param<int>("scene_cache", 3, "scenes kept").outside_dataset_record(),
                            param<std::string>("rays", "packets", "kernel").outside_dataset_record(),
                            param<int>("test_scenes", 10, "scenes")};
  auto record = [&](const char* yaml) { return dataset_environment_yaml(YAML::Load(yaml), params); };
  const std::string faster = record("{type: apartment, render_threads: 1, scene_cache: 9, rays: coherent}");
  EXPECT_EQ(faster, record("{type: apartment}"));
  Dataset d = made_with(s);
  d.environment_config = record("{type: apartment}");
  EXPECT_TRUE(dataset_mismatches(d, s, faster).empty());
  // Undeclared, a key is recorded.
  EXPECT_NE(dataset_environment_yaml(YAML::Load("{type: apartment, rays: coherent}"), {}), record("{type: apartment}"));
  // A key that shapes episodes still counts.
  const auto m = dataset_mismatches(d, s, record("{type: apartment, rays: single, test_scenes: 3}"));
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].config_value, "{type: apartment, test_scenes: 3}");
}

TEST(DatasetCheck, ADatasetThatDidNotRecordItsSettingsMustBeRegenerated) {
  const Settings s;
  Dataset old = made_with(s);
  old.episode_settings.clear();
  const auto m = dataset_mismatches(old, s, "type: apartment\n");
  ASSERT_EQ(m.size(), episode_settings(s).size());
  EXPECT_EQ(m[0].dataset_value, "(not recorded)");
  const std::string text = dataset_mismatch_message("d", "c.yaml", m);
  EXPECT_NE(text.find("agent.body_radius is not recorded in the dataset (written by an older qnav) but 0.2 in the "
                      "config"),
            std::string::npos)
      << text;
}

}  // namespace

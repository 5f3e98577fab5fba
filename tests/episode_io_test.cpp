// Episode datasets: round trip and clear errors for malformed files.
#include <gtest/gtest.h>

#include <fstream>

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

}  // namespace

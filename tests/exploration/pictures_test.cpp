// The map picture (Fig. 2 middle row) and the exploration benchmark's curve arithmetic.
#include <gtest/gtest.h>

#include <cmath>

#include "qnav/evaluation/exploration.hpp"
#include "qnav/evaluation/map_picture.hpp"
#include "test_grid.hpp"

namespace qnav {
namespace {

using qnav::test::TestGrid;
using V = Eigen::Vector3d;

int count_pixels(const ImageRGB& img, bool (*pred)(const std::uint8_t*)) {
  int n = 0;
  for (int v = 0; v < img.height; ++v)
    for (int u = 0; u < img.width; ++u) n += pred(img.at(u, v));
  return n;
}
bool reddish(const std::uint8_t* p) { return p[0] > 150 && p[1] < 60 && p[2] < 60; }
bool white(const std::uint8_t* p) { return p[0] == 255 && p[1] == 255 && p[2] == 255; }

TEST(MapPicture, DrawsOccupiedVoxelsAndTheActionNodes) {
  TestGrid map;
  map.set(V(0, 0, 0), V(4, 3, 2.5), VoxelState::free);
  map.set(V(0, 0, 0), V(4, 3, 0.05), VoxelState::occupied);      // floor
  map.set(V(0, 2.95, 0), V(4, 3.0, 2.5), VoxelState::occupied);  // a wall
  const Pose pose = Pose::from_position_yaw(V(1, 1, 1.2), 0.3);
  MapPictureOptions o;
  o.width = 320;
  o.height = 240;
  const ImageRGB empty_nodes = draw_map_picture(map, {}, -1, {}, pose, o);
  ASSERT_EQ(empty_nodes.width, 320);
  ASSERT_EQ(empty_nodes.height, 240);
  const int background = count_pixels(empty_nodes, white);
  EXPECT_LT(background, 320 * 240 * 0.8);  // the voxels cover much of the frame
  std::vector<ActionNode> nodes(2);
  nodes[0].viewpoint.position = V(2.5, 1.5, 1.2);
  nodes[1].viewpoint.position = V(3.5, 0.8, 1.2);
  const ImageRGB with_nodes = draw_map_picture(map, nodes, 1, {V(1, 1, 1.2), V(2, 1.2, 1.2)}, pose, o);
  // The spheres: pixels that became red (the top of the wall is red already, by height).
  int became_red = 0;
  for (int v = 0; v < o.height; ++v)
    for (int u = 0; u < o.width; ++u) became_red += reddish(with_nodes.at(u, v)) && !reddish(empty_nodes.at(u, v));
  EXPECT_GT(became_red, 30);
  // A map with nothing in it gives a blank picture rather than failing.
  TestGrid blank;
  const ImageRGB nothing = draw_map_picture(blank, {}, -1, {}, pose, o);
  EXPECT_GT(count_pixels(nothing, white), 320 * 240 * 0.9);
}

bool orange(const std::uint8_t* p) { return p[0] > 200 && p[1] > 100 && p[1] < 180 && p[2] < 60; }

TEST(MapPicture, DrawsThePolicysTourInOrder) {
  TestGrid map;
  map.set(V(0, 0, 0), V(4, 3, 2.5), VoxelState::free);
  map.set(V(0, 0, 0), V(4, 3, 0.05), VoxelState::occupied);
  const Pose pose = Pose::from_position_yaw(V(0.5, 0.5, 1.2), 0.0);
  MapPictureOptions o;
  o.width = 320;
  o.height = 240;
  std::vector<ActionNode> nodes(2);
  nodes[0].viewpoint.position = V(3.5, 0.5, 1.2);
  nodes[1].viewpoint.position = V(3.5, 2.5, 1.2);
  const ImageRGB plain = draw_map_picture(map, nodes, 0, {}, pose, o);
  const std::vector<Viewpoint> tour{nodes[0].viewpoint, nodes[1].viewpoint};
  const ImageRGB toured = draw_map_picture(map, nodes, 0, {}, pose, o, nullptr, &tour);
  EXPECT_EQ(count_pixels(plain, orange), 0);
  EXPECT_GT(count_pixels(toured, orange), 200);  // two legs of about 100 pixels
  const std::vector<Viewpoint> empty;
  EXPECT_EQ(count_pixels(draw_map_picture(map, nodes, 0, {}, pose, o, nullptr, &empty), orange), 0);
}

ExplorationCurve curve(std::vector<std::pair<double, double>> pts, std::string scene = "s") {
  ExplorationCurve c;
  c.points = std::move(pts);
  c.scene_id = std::move(scene);
  return c;
}

TEST(ExplorationCurves, StepwiseFractionsMeansAndArea) {
  const ExplorationCurve a = curve({{0.0, 0.1}, {1.0, 0.3}, {2.0, 0.5}});
  EXPECT_DOUBLE_EQ(fraction_at(a, 0.5), 0.1);
  EXPECT_DOUBLE_EQ(fraction_at(a, 1.0), 0.3);
  EXPECT_DOUBLE_EQ(fraction_at(a, 10.0), 0.5);  // ended early: keeps its last value
  const ExplorationCurve b = curve({{0.0, 0.3}, {2.0, 0.7}});
  const auto mean = mean_curve({a, b}, 2.0, 1.0);
  ASSERT_EQ(mean.size(), 3u);
  EXPECT_DOUBLE_EQ(mean[0], 0.2);
  EXPECT_DOUBLE_EQ(mean[1], 0.3);
  EXPECT_DOUBLE_EQ(mean[2], 0.6);
  // Trapezoids over [0, 2]: (0.2 + 0.3) / 2 + (0.3 + 0.6) / 2 = 0.7, normalised by 2 m.
  EXPECT_DOUBLE_EQ(area_under_curve(mean, 1.0), 0.35);
  EXPECT_DOUBLE_EQ(area_under_curve(std::vector<double>(5, 1.0), 0.5), 1.0);
  // The mean curve's area is the mean of the runs' areas.
  EXPECT_NEAR(run_area(a, 2.0, 1.0), (0.2 + 0.4) / 2.0, 1e-12);
  EXPECT_NEAR(0.5 * (run_area(a, 2.0, 1.0) + run_area(b, 2.0, 1.0)), area_under_curve(mean, 1.0), 1e-12);
  const ImageRGB plot = plot_exploration({{"a", {a}}, {"b", {b}}}, 2.0);
  EXPECT_EQ(plot.width, 800);
  EXPECT_GT(count_pixels(plot, reddish), 100);  // the first method's curve and label
}

TEST(ExplorationCurves, TheIntervalsResampleScenesWithTheirRuns) {
  // Flat curves: a run's area is its fraction. Scene s0 has two runs (0.2, 0.4), s1 one (0.9).
  auto flat = [](double f, const char* scene) { return curve({{0.0, f}, {2.0, f}}, scene); };
  const std::vector<ExplorationCurve> runs{flat(0.2, "s0"), flat(0.4, "s0"), flat(0.9, "s1")};
  const AreaInterval one = scene_bootstrap_area(runs, 2.0, 0.5, 4000, 3);
  EXPECT_EQ(one.scenes, 2);
  EXPECT_NEAR(one.value, 0.5, 1e-12);  // the mean over the three runs
  // The resampled means are 0.3 (s0 twice), 0.9 (s1 twice) or 0.5 (one of each): the interval
  // spans the extremes, and a scene's runs are never split (0.2 or 0.4 alone never appear).
  EXPECT_NEAR(one.ci.lo, 0.3, 1e-12);
  EXPECT_NEAR(one.ci.hi, 0.9, 1e-12);
  EXPECT_EQ(scene_bootstrap_area(runs, 2.0, 0.5, 4000, 3).ci.lo, one.ci.lo);  // seeded
  // Paired: a config 0.1 better on s0 and 0.3 worse on s1; a scene only b has is left out.
  const std::vector<ExplorationCurve> better{flat(0.4, "s0"), flat(0.6, "s1")};
  const std::vector<ExplorationCurve> base{flat(0.3, "s0"), flat(0.9, "s1"), flat(0.5, "s2")};
  const PairedAreaInterval d = paired_scene_bootstrap_area(better, base, 2.0, 0.5, 4000, 3);
  EXPECT_EQ(d.scenes, 2);
  EXPECT_EQ(d.better, 1);
  EXPECT_EQ(d.worse, 1);
  EXPECT_NEAR(d.value, (0.1 - 0.3) / 2.0, 1e-12);
  EXPECT_NEAR(d.ci.lo, -0.3, 1e-12);
  EXPECT_NEAR(d.ci.hi, 0.1, 1e-12);
  // Identical configs differ by exactly nothing.
  const PairedAreaInterval same = paired_scene_bootstrap_area(base, base, 2.0, 0.5, 100, 1);
  EXPECT_EQ(same.value, 0.0);
  EXPECT_EQ(same.ci.lo, 0.0);
  EXPECT_EQ(same.ci.hi, 0.0);
  EXPECT_EQ(same.better + same.worse, 0);
  EXPECT_EQ(scene_bootstrap_area({}, 2.0, 0.5, 100, 1).scenes, 0);
}

}  // namespace
}  // namespace qnav

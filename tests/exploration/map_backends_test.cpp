// The two occupancy-map backends (octomap, voxel_grid) on the same rendered frames of a
// hand-built room: they classify >= 99% of the observed voxels alike, and both follow the
// depth-cleaning rules (+Inf clears up to the range; NaN, zero and -Inf integrate nothing;
// hits are occupied).
#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <iostream>
#include <limits>
#include <memory>

#include "qnav/config/config.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/mapping/voxel_traversal.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/sim/renderer.hpp"
#include "qnav/stages/occupancy_map.hpp"
#include "../mesh_util.hpp"

namespace qnav {
namespace {

using qnav::test::add_box;

// A 7 x 5 x 2.7 m room with a doorway-less partition, a table and a cabinet.
std::shared_ptr<sim::TriMesh> room() {
  auto m = std::make_shared<sim::TriMesh>();
  sim::Material grey;
  grey.name = "grey";
  m->materials = {grey};
  add_box(*m, {-0.1f, -0.1f, -0.1f}, {7.1f, 5.1f, 0.0f});   // floor
  add_box(*m, {-0.1f, -0.1f, 2.7f}, {7.1f, 5.1f, 2.8f});    // ceiling
  add_box(*m, {-0.1f, -0.1f, 0.0f}, {0.0f, 5.1f, 2.7f});    // walls
  add_box(*m, {7.0f, -0.1f, 0.0f}, {7.1f, 5.1f, 2.7f});
  add_box(*m, {0.0f, -0.1f, 0.0f}, {7.0f, 0.0f, 2.7f});
  add_box(*m, {0.0f, 5.0f, 0.0f}, {7.0f, 5.1f, 2.7f});
  add_box(*m, {4.0f, 0.0f, 0.0f}, {4.1f, 3.0f, 2.7f});      // partition
  add_box(*m, {1.5f, 1.0f, 0.7f}, {2.5f, 2.0f, 0.75f});     // table top
  add_box(*m, {5.5f, 4.0f, 0.0f}, {6.5f, 4.6f, 1.8f});      // cabinet
  return m;
}

PluginRegistry& registry() {
  static PluginRegistry reg({QNAV_BUILD_PLUGIN_DIR});
  return reg;
}

std::unique_ptr<OccupancyMap> make_map(const std::string& type) {
  StageConfig sc = StageConfig::of_type(type);
  sc.key_path = "pipeline.occupancy_map";
  return registry().create<OccupancyMap>(sc, Settings{});
}

std::unique_ptr<OccupancyMap> make_map_from(const std::string& yaml) {
  const Config c = Config::parse("m: " + yaml + "\n", "inline.yaml");
  return registry().create<OccupancyMap>(c.stage("m"), Settings{});
}

// Renders the room's depth from `pose` and integrates the frame into every map of `maps`.
void observe(const sim::Renderer& renderer, const CameraModel& cam, const Pose& pose,
             std::initializer_list<OccupancyMap*> maps) {
  DepthImage depth;
  renderer.render(pose, cam, nullptr, &depth, nullptr);
  for (OccupancyMap* m : maps) m->integrate(depth, pose, cam);
}

TEST(MapBackends, ClassifyTheObservedVoxelsAlike) {
  const sim::Renderer renderer(room(), {}, sim::RenderOptions{});
  const CameraModel cam = CameraModel::from_fov(256, 256, 90, 90);
  auto octo = make_map("octomap");
  auto grid = make_map("voxel_grid");
  // A flight through the room, turning on the way: 24 frames.
  for (int i = 0; i < 24; ++i) {
    const Eigen::Vector3d p(1.0 + 0.2 * i, 3.8 - 0.05 * i, 1.0 + 0.02 * i);
    observe(renderer, cam, Pose::from_position_yaw(p, -0.6 + 0.35 * i), {octo.get(), grid.get()});
  }
  ASSERT_EQ(octo->update_count(), 24u);
  ASSERT_EQ(grid->update_count(), 24u);
  const Eigen::AlignedBox3d box = octo->known_bounds();
  ASSERT_FALSE(box.isEmpty());
  size_t observed = 0, same = 0, occupied = 0;
  size_t confusion[3][3] = {};
  const Eigen::Vector3i lo = voxel_key(box.min(), 0.1), hi = voxel_key(box.max(), 0.1);
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const Eigen::Vector3d c = voxel_center({x, y, z}, 0.1);
        const VoxelState a = octo->state(c), b = grid->state(c);
        if (a == VoxelState::unknown && b == VoxelState::unknown) continue;
        ++observed;
        same += a == b;
        ++confusion[static_cast<int>(a)][static_cast<int>(b)];
        occupied += a == VoxelState::occupied;
      }
  EXPECT_GT(observed, 50000u);
  EXPECT_GT(occupied, 3000u);
  const double agreement = static_cast<double>(same) / static_cast<double>(observed);
  RecordProperty("agreement", std::to_string(agreement));
  std::cout << "octomap and voxel_grid agree on " << same << " of " << observed << " observed voxels (" << agreement
            << ")\n";
  EXPECT_GE(agreement, 0.99) << same << " of " << observed << "; octomap unknown/free/occupied vs voxel_grid: "
                              << confusion[0][1] << " " << confusion[0][2] << " | " << confusion[1][0] << " "
                              << confusion[1][2] << " | " << confusion[2][0] << " " << confusion[2][1];
  // Surfaces are occupied and the air in front of them free, in both.
  for (const OccupancyMap* m : {octo.get(), grid.get()}) {
    EXPECT_EQ(m->state({4.05, 1.5, 1.5}), VoxelState::occupied);  // the partition
    EXPECT_EQ(m->state({3.0, 1.5, 1.5}), VoxelState::free);
    EXPECT_EQ(m->state({2.0, 1.5, 0.72}), VoxelState::occupied);  // the table top
    const MapRayHit hit = m->cast_ray({3.0, 1.5, 1.5}, {1, 0, 0}, 4.0);
    ASSERT_TRUE(hit.hit);
    EXPECT_NEAR(hit.distance, 1.0, 0.11);
    EXPECT_NEAR(m->clearance({3.75, 1.5, 1.5}, 1.0, false), 0.25, 0.06);  // the partition's face voxels
  }
}

// The octomap backend's inner nodes are refreshed never (the default) or every frame: no
// voxel's state differs, inside the dense mirror or outside it (a 2 m mirror, so most of the
// room is answered by the tree itself), after every frame.
TEST(MapBackends, OctomapInnerNodeRefreshChangesNoVoxel) {
  const sim::Renderer renderer(room(), {}, sim::RenderOptions{});
  const CameraModel cam = CameraModel::from_fov(256, 256, 90, 90);
  auto never = make_map_from("{type: octomap, mirror_extent: [2, 2, 2]}");
  auto every = make_map_from("{type: octomap, mirror_extent: [2, 2, 2], inner_update_interval: 1}");
  size_t compared = 0, known = 0;
  for (int i = 0; i < 12; ++i) {
    observe(renderer, cam, Pose::from_position_yaw({1.0 + 0.4 * i, 3.8 - 0.1 * i, 1.2}, -0.6 + 0.7 * i),
            {never.get(), every.get()});
    for (double z = 0.05; z < 2.7; z += 0.2)
      for (double y = 0.05; y < 5.0; y += 0.1)
        for (double x = 0.05; x < 7.0; x += 0.1) {
          const VoxelState a = never->state({x, y, z});
          ASSERT_EQ(a, every->state({x, y, z})) << "frame " << i << " at " << x << " " << y << " " << z;
          ++compared;
          known += a != VoxelState::unknown;
        }
  }
  EXPECT_GT(known, compared / 4);
}

TEST(MapBackends, FollowTheDepthCleaningRules) {
  const CameraModel cam = CameraModel::from_fov(256, 256, 90, 90);
  for (const char* type : {"octomap", "voxel_grid"}) {
    auto map = make_map(type);
    // Right half (image columns 128..255 look to the right, -y): +Inf, no return within range.
    // Left half, top rows: 0 (too near); middle rows: NaN (invalid); bottom rows: -Inf.
    DepthImage depth(256, 256, std::numeric_limits<float>::infinity());
    for (int v = 0; v < 256; ++v)
      for (int u = 0; u < 128; ++u)
        *depth.at(u, v) = v < 85 ? 0.0f
                                 : v < 170 ? std::numeric_limits<float>::quiet_NaN() : -std::numeric_limits<float>::infinity();
    const Pose pose = Pose::from_position_yaw({0.05, 0.05, 1.05}, 0.0);
    map->integrate(depth, pose, cam);
    // +Inf cleared space up to max_range (4.5 m) but made nothing occupied.
    EXPECT_EQ(map->state({3.0, -0.5, 1.05}), VoxelState::free) << type;   // right of centre
    EXPECT_EQ(map->state({5.0, -0.5, 1.05}), VoxelState::unknown) << type;  // beyond the range
    // Zero, NaN and -Inf cleared nothing: a real camera's invalid pixels carry no free space.
    EXPECT_EQ(map->state({3.0, 1.0, 2.3}), VoxelState::unknown) << type;   // zero rows (above centre)
    EXPECT_EQ(map->state({3.0, 1.0, 1.05}), VoxelState::unknown) << type;  // NaN rows
    EXPECT_EQ(map->state({3.0, 1.0, -0.2}), VoxelState::unknown) << type;  // -Inf rows (below centre)
    // A NaN frame alone changes nothing at all.
    auto fresh = make_map(type);
    fresh->integrate(DepthImage(256, 256, std::numeric_limits<float>::quiet_NaN()), pose, cam);
    EXPECT_EQ(fresh->state({1.0, 0.05, 1.05}), VoxelState::unknown) << type;
    EXPECT_EQ(fresh->state({3.0, -0.5, 1.05}), VoxelState::unknown) << type;
    // A wall 2 m ahead.
    DepthImage wall(256, 256, 2.0f);
    map->integrate(wall, pose, cam);
    EXPECT_EQ(map->state({2.05, 0.05, 1.05}), VoxelState::occupied) << type;
    EXPECT_EQ(map->state({1.5, 0.05, 1.05}), VoxelState::free) << type;
    EXPECT_FALSE(map->changed_region(0).isEmpty());
    EXPECT_TRUE(map->changed_region(2).isEmpty());
    map->reset();
    EXPECT_EQ(map->state({1.5, 0.05, 1.05}), VoxelState::unknown) << type;
    EXPECT_EQ(map->update_count(), 0u);
  }
}

}  // namespace
}  // namespace qnav

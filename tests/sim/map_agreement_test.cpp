// The two occupancy-map backends on a furnished apartment: a flight through every room
// (eight frames turning 45° at a free point near each room's centre, as the stage benchmarks
// fly). They must classify >= 99% of the observed voxels alike on real furniture too.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "qnav/config/settings.hpp"
#include "qnav/mapping/voxel_traversal.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/sim/apartment_generator.hpp"
#include "qnav/sim/renderer.hpp"
#include "qnav/stages/occupancy_map.hpp"

namespace qnav {
namespace {

TEST(MapBackends, AgreeOnAFurnishedApartment) {
  const sim::FurnitureCatalog catalog = sim::FurnitureCatalog::load(sim::FurnitureCatalog::default_files());
  const sim::Scene scene = sim::build_apartment("agreement", 900000, sim::ApartmentOptions{}, catalog,
                                                sim::default_textures_jar());
  const sim::Renderer renderer(std::make_shared<sim::TriMesh>(scene.mesh), scene.lights, sim::RenderOptions{});
  PluginRegistry registry({QNAV_BUILD_PLUGIN_DIR});
  auto make = [&](const char* type) {
    StageConfig sc = StageConfig::of_type(type);
    sc.key_path = "pipeline.occupancy_map";
    return registry.create<OccupancyMap>(sc, Settings{});
  };
  auto octo = make("octomap");
  auto grid = make("voxel_grid");
  const CameraModel cam = CameraModel::from_fov(256, 256, 90, 90);
  DepthImage depth;
  int frames = 0;
  for (const auto& room : scene.rooms) {
    const Eigen::Vector2d c = room.footprint.center();
    for (double r = 0.0; r < 1.5; r += 0.1) {
      Eigen::Vector3d p(c.x() + r, c.y(), scene.floor_z + 1.2);
      if (renderer.distance(p.cast<float>(), 1.0f) < 0.3f) continue;
      for (int k = 0; k < 8; ++k) {
        const Pose pose = Pose::from_position_yaw(p, k * M_PI / 4);
        renderer.render(pose, cam, nullptr, &depth, nullptr);
        octo->integrate(depth, pose, cam);
        grid->integrate(depth, pose, cam);
        ++frames;
      }
      break;
    }
  }
  ASSERT_GE(frames, 24);
  const Eigen::AlignedBox3d box = octo->known_bounds().merged(grid->known_bounds());
  size_t observed = 0, same = 0;
  const Eigen::Vector3i lo = voxel_key(box.min(), 0.1), hi = voxel_key(box.max(), 0.1);
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const VoxelState a = octo->voxel_state({x, y, z}), b = grid->voxel_state({x, y, z});
        if (a == VoxelState::unknown && b == VoxelState::unknown) continue;
        ++observed;
        same += a == b;
      }
  const double agreement = static_cast<double>(same) / static_cast<double>(observed);
  RecordProperty("agreement", std::to_string(agreement));
  std::cout << frames << " frames: octomap and voxel_grid agree on " << same << " of " << observed
            << " observed voxels (" << agreement << ")\n";
  EXPECT_GT(observed, 100000u);
  EXPECT_GE(agreement, 0.99);
}

}  // namespace
}  // namespace qnav

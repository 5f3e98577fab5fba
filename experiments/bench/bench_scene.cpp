#include "bench_scene.hpp"

#include <cmath>

namespace qnav::bench {

const sim::FurnitureCatalog& catalog() {
  static const sim::FurnitureCatalog c = sim::FurnitureCatalog::load(sim::FurnitureCatalog::default_files());
  return c;
}

const sim::Scene& scene() {
  static const sim::Scene s =
      sim::build_apartment("bench", 900000, sim::ApartmentOptions{}, catalog(), sim::default_textures_jar());
  return s;
}

const sim::Renderer& renderer() {
  static const sim::Renderer r(std::make_shared<sim::TriMesh>(scene().mesh), scene().lights, sim::RenderOptions{});
  return r;
}

CameraModel camera() { return CameraModel::from_fov(256, 256, 90, 90); }

PluginRegistry& plugin_registry() {
  static PluginRegistry reg({QNAV_BUILD_PLUGIN_DIR});
  return reg;
}

const Settings& default_settings() {
  static const Settings s;
  return s;
}

const std::vector<Frame>& recorded_flight() {
  static const std::vector<Frame> frames = [] {
    std::vector<Frame> out;
    const float floor_z = 0.0f;
    for (const auto& room : scene().rooms) {
      const Eigen::Vector2d c = room.footprint.center();
      // The nearest point to the centre where a 0.3 m sphere is free.
      Eigen::Vector3d p(c.x(), c.y(), floor_z + 1.2);
      bool found = false;
      for (double r = 0.0; r < 1.5 && !found; r += 0.1)
        for (int k = 0; k < 16 && !found; ++k) {
          const Eigen::Vector3d q(c.x() + r * std::cos(k * M_PI / 8), c.y() + r * std::sin(k * M_PI / 8), p.z());
          if (renderer().distance(q.cast<float>(), 1.0f) >= 0.3f) {
            p = q;
            found = true;
          }
        }
      if (!found) continue;
      for (int k = 0; k < 8; ++k) {
        Frame f;
        f.pose = Pose::from_position_yaw(p, k * M_PI / 4);
        renderer().render(f.pose, camera(), nullptr, &f.depth, nullptr);
        out.push_back(std::move(f));
      }
    }
    return out;
  }();
  return frames;
}

}  // namespace qnav::bench

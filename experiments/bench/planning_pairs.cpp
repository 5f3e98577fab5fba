#include "planning_pairs.hpp"

#include <algorithm>
#include <cmath>

#include "bench_scene.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/planning/grid_search.hpp"
#include "qnav/plugin/registry.hpp"

namespace qnav::bench {

namespace {

MapSafety safety_at(const Eigen::Vector3d& start) {
  MapSafety s;
  s.radius = default_settings().agent.body_radius + 0.1;
  s.unknown_is_free = false;
  s.start = start;
  s.min_z = 0.4;
  s.max_z = 2.2;
  return s;
}

bool segment_fits(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const MapSafety& s) {
  const int n = static_cast<int>(std::ceil((b - a).norm() / 0.05));
  for (int k = 0; k <= n; ++k)
    if (!body_fits(map, a + (b - a) * (static_cast<double>(k) / n), s)) return false;
  return true;
}

}  // namespace

const Scenario& planning_pairs() {
  static const Scenario sc = [] {
    Scenario out;
    StageConfig cfg = StageConfig::of_type("voxel_grid");
    cfg.key_path = "pipeline.occupancy_map";
    out.map = plugin_registry().create<OccupancyMap>(cfg, default_settings());
    const auto& frames = recorded_flight();
    for (const auto& f : frames) out.map->integrate(f.depth, f.pose, camera());
    const OccupancyMap& map = *out.map;
    const Eigen::AlignedBox3d known = map.known_bounds();
    // Recorded poses repeat eight times per room (the turns); each distinct one is a start.
    for (size_t i = 0; i < frames.size(); i += 8) {
      const Eigen::Vector3d a = frames[i].pose.position;
      const MapSafety s = safety_at(a);
      std::vector<Eigen::Vector3d> goals;
      for (double x = known.min().x(); x <= known.max().x(); x += 0.25)
        for (double y = known.min().y(); y <= known.max().y(); y += 0.25) {
          const Eigen::Vector3d b(x, y, a.z());
          const double d = (b - a).norm();
          if (d >= 4.8 && d <= 5.2 && map.state(b) == VoxelState::free && body_fits(map, b, s)) goals.push_back(b);
        }
      std::stable_sort(goals.begin(), goals.end(), [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
        return std::abs((u - a).norm() - 5.0) < std::abs((v - a).norm() - 5.0);
      });
      size_t taken = 0;
      for (size_t k = 0; k < goals.size() && k < 200; ++k) {
        const Eigen::Vector3d& b = goals[k];
        bool spread = true;  // up to three goals per start, in different directions
        for (size_t j = out.pairs.size() - taken; j < out.pairs.size(); ++j) spread &= (out.pairs[j].goal - b).norm() >= 3.0;
        if (!spread) continue;
        const GridShape grid = planning_grid(map, a, b, 0.5);
        const AStarResult geo = astar(grid, grid.cell_of(a), grid.cell_of(b), map_passable(map, grid, s), 400000);
        // A 5 m plan: the path may go around something, not through the next room but one.
        if (!geo.reached || geo.length > 1.25 * (b - a).norm()) continue;
        out.pairs.push_back({a, b, s, !segment_fits(map, a, b, s)});
        if (++taken == 3) break;
      }
    }
    return out;
  }();
  return sc;
}


}  // namespace qnav::bench

#include "qnav/planning/map_safety.hpp"

#include <cmath>

namespace qnav {

namespace {
const std::vector<Eigen::Vector3d>& sphere_directions() {
  static const std::vector<Eigen::Vector3d> dirs = [] {
    std::vector<Eigen::Vector3d> d;
    for (int z = -1; z <= 1; ++z)
      for (int y = -1; y <= 1; ++y)
        for (int x = -1; x <= 1; ++x)
          if (x || y || z) d.push_back(Eigen::Vector3d(x, y, z).normalized());
    return d;
  }();
  return dirs;
}
}  // namespace

bool body_fits(const OccupancyMap& map, const Eigen::Vector3d& p, const MapSafety& s) {
  if (p.z() < s.min_z || p.z() > s.max_z) return false;
  const bool near_start = (p - s.start).norm() <= s.free_start_radius;
  auto ok = [&](const Eigen::Vector3d& q) {
    const VoxelState v = map.state(q);
    if (v == VoxelState::occupied) return false;
    if (v == VoxelState::unknown) return s.unknown_is_free || near_start || (q - s.start).norm() <= s.free_start_radius;
    return true;
  };
  if (!ok(p)) return false;
  for (const auto& d : sphere_directions())
    if (!ok(p + d * s.radius)) return false;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1}) {
      Eigen::Vector3d q = p;
      q[axis] += sign * 0.5 * s.radius;
      if (!ok(q)) return false;
    }
  return true;
}

Passable map_passable(const OccupancyMap& map, const GridShape& grid, const MapSafety& safety) {
  return [&map, grid, safety](const Eigen::Vector3i& c) { return body_fits(map, grid.center(c), safety); };
}

GridShape planning_grid(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double margin) {
  Eigen::AlignedBox3d box = map.known_bounds();
  box.extend(a);
  box.extend(b);
  GridShape g;
  g.resolution = map.resolution();
  // Align to the map's voxel grid so cell centres are voxel centres.
  const Eigen::Vector3d lo = ((box.min().array() - margin) / g.resolution).floor() * g.resolution;
  const Eigen::Vector3d hi = ((box.max().array() + margin) / g.resolution).ceil() * g.resolution;
  g.origin = lo;
  g.dims = ((hi - lo).array() / g.resolution).round().cast<int>().max(1);
  return g;
}

}  // namespace qnav

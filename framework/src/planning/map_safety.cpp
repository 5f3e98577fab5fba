#include "qnav/planning/map_safety.hpp"

#include <cmath>

#include "qnav/mapping/voxel_traversal.hpp"

namespace qnav {

BodyClass body_class(const OccupancyMap& map, const Eigen::Vector3d& p, double radius) {
  // A voxel is known only as a cube: the surface that made it occupied may lie anywhere inside
  // it, up to half its diagonal (0.087 m at 0.1 m) nearer than its centre. So the ball is tested
  // against each voxel's box, not its centre: a body that keeps `radius` from every occupied box
  // keeps `radius` from the mapped surface itself.
  const double res = map.resolution();
  const double half = 0.5 * res;
  const Eigen::Vector3i c = voxel_key(p, res);
  const int n = static_cast<int>(std::ceil(radius / res)) + 1;
  const double r2 = (radius + 1e-6) * (radius + 1e-6);  // a box exactly at the radius counts
  bool unknown = false;
  for (int dz = -n; dz <= n; ++dz)
    for (int dy = -n; dy <= n; ++dy)
      for (int dx = -n; dx <= n; ++dx) {
        const Eigen::Vector3i k = c + Eigen::Vector3i(dx, dy, dz);
        const Eigen::Vector3d gap = ((voxel_center(k, res) - p).cwiseAbs().array() - half).cwiseMax(0.0);
        if (gap.squaredNorm() > r2) continue;
        const VoxelState v = map.voxel_state(k);
        if (v == VoxelState::occupied) return BodyClass::blocked;
        unknown |= v == VoxelState::unknown;
      }
  return unknown ? BodyClass::touches_unknown : BodyClass::clear;
}

bool body_fits(const OccupancyMap& map, const Eigen::Vector3d& p, const MapSafety& s) {
  if (p.z() < s.min_z || p.z() > s.max_z) return false;
  const BodyClass b = body_class(map, p, s.radius);
  if (b == BodyClass::blocked) return false;
  if (b == BodyClass::touches_unknown)
    return s.unknown_is_free || (p - s.start).norm() <= s.free_start_radius;  // near the start the body is there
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

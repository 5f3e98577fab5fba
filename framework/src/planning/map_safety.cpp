#include "qnav/planning/map_safety.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "qnav/error.hpp"
#include "qnav/mapping/voxel_traversal.hpp"

namespace qnav {

void for_each_voxel_in_reach(const OccupancyMap& map, const Eigen::Vector3d& p, double radius,
                             const std::function<bool(const Eigen::Vector3i&, VoxelState)>& visit) {
  // A voxel is known only as a cube: the surface that made it occupied may lie anywhere inside
  // it, up to half its diagonal (0.087 m at 0.1 m) nearer than its centre. So the ball is tested
  // against each voxel's box, not its centre: a body that keeps `radius` from every occupied box
  // keeps `radius` from the mapped surface itself.
  const double res = map.resolution();
  const double half = 0.5 * res;
  const Eigen::Vector3i c = voxel_key(p, res);
  const int n = static_cast<int>(std::ceil(radius / res)) + 1;
  const double r2 = (radius + 1e-6) * (radius + 1e-6);  // a box exactly at the radius counts
  // Squared gap between p and the boxes of the voxels at offset -n..n along each axis.
  constexpr int kMaxSpan = 128;
  if (2 * n + 1 > kMaxSpan)
    throw Error("map safety: a body radius of " + std::to_string(radius) + " m spans more than " +
                std::to_string(kMaxSpan / 2 - 1) + " voxels of " + std::to_string(res) + " m");
  double gap2[3][kMaxSpan];
  const Eigen::Vector3d centre = voxel_center(c, res);
  for (int axis = 0; axis < 3; ++axis)
    for (int d = -n; d <= n; ++d) {
      const double g = std::max(0.0, std::abs(centre[axis] + d * res - p[axis]) - half);
      gap2[axis][d + n] = g * g;
    }
  for (int dz = -n; dz <= n; ++dz) {
    const double gz = gap2[2][dz + n];
    if (gz > r2) continue;
    for (int dy = -n; dy <= n; ++dy) {
      const double gyz = gz + gap2[1][dy + n];
      if (gyz > r2) continue;
      for (int dx = -n; dx <= n; ++dx) {
        if (gyz + gap2[0][dx + n] > r2) continue;
        const Eigen::Vector3i k = c + Eigen::Vector3i(dx, dy, dz);
        if (!visit(k, map.voxel_state(k))) return;
      }
    }
  }
}

BodyClass body_class(const OccupancyMap& map, const Eigen::Vector3d& p, double radius) {
  BodyClass out = BodyClass::clear;
  for_each_voxel_in_reach(map, p, radius, [&](const Eigen::Vector3i&, VoxelState v) {
    if (v == VoxelState::occupied) {
      out = BodyClass::blocked;
      return false;
    }
    if (v == VoxelState::unknown) out = BodyClass::touches_unknown;
    return true;
  });
  return out;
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

// Default ray casting and clearance of OccupancyMap, written against state() so that every
// backend has them.
#include <cmath>

#include "qnav/mapping/voxel_traversal.hpp"
#include "qnav/stages/occupancy_map.hpp"

namespace qnav {

MapRayHit OccupancyMap::cast_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                 double max_range) const {
  MapRayHit out;
  const double n = direction.norm();
  if (!(n > 0) || !(max_range > 0) || !origin.allFinite()) return out;
  const Eigen::Vector3d dir = direction / n;
  const double res = resolution();
  traverse_voxels(origin, origin + dir * max_range, res, true, [&](const Eigen::Vector3i& k) {
    const VoxelState s = voxel_state(k);
    if (s == VoxelState::occupied) {
      out.hit = true;
      out.voxel = k;
      out.distance = voxel_entry_distance(origin, dir, k, res);
      return false;
    }
    if (s == VoxelState::unknown) ++out.unknown_crossed;
    return true;
  });
  return out;
}

VoxelState OccupancyMap::voxel_state(const Eigen::Vector3i& key) const { return state(voxel_center(key, resolution())); }

bool OccupancyMap::changed_voxels(std::uint64_t, std::vector<Eigen::Vector3i>&) const { return false; }

double OccupancyMap::clearance(const Eigen::Vector3d& p, double max_distance, bool unknown_is_obstacle) const {
  const double res = resolution();
  const Eigen::Vector3i c = voxel_key(p, res);
  const int r = static_cast<int>(std::ceil(max_distance / res));
  double best2 = max_distance * max_distance;
  for (int dz = -r; dz <= r; ++dz)
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const Eigen::Vector3d q = voxel_center(c + Eigen::Vector3i(dx, dy, dz), res);
        const double d2 = (q - p).squaredNorm();
        if (d2 >= best2) continue;
        const VoxelState s = voxel_state(c + Eigen::Vector3i(dx, dy, dz));
        if (s == VoxelState::occupied || (unknown_is_obstacle && s == VoxelState::unknown)) best2 = d2;
      }
  return std::sqrt(best2);
}

}  // namespace qnav

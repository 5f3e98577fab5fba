#include "qnav/evaluation/contact_map.hpp"

#include <cmath>

#include "qnav/mapping/voxel_traversal.hpp"

namespace qnav {

ContactMap map_at_contact(const OccupancyMap& map, const Eigen::Vector3d& p, double radius) {
  const double res = map.resolution(), half = 0.5 * res;
  const Eigen::Vector3i c = voxel_key(p, res);
  const int n = static_cast<int>(std::ceil(radius / res)) + 1;
  ContactMap out;
  for (int dz = -n; dz <= n; ++dz)
    for (int dy = -n; dy <= n; ++dy)
      for (int dx = -n; dx <= n; ++dx) {
        const Eigen::Vector3i k = c + Eigen::Vector3i(dx, dy, dz);
        const Eigen::Vector3d gap = ((voxel_center(k, res) - p).cwiseAbs().array() - half).cwiseMax(0.0);
        if (gap.norm() > radius) continue;
        switch (map.voxel_state(k)) {
          case VoxelState::occupied: ++out.occupied; break;
          case VoxelState::unknown: ++out.unknown; break;
          case VoxelState::free: ++out.free; break;
        }
      }
  return out;
}

std::string describe(const ContactMap& c) {
  return "the map within the body radius of the contact: " + std::to_string(c.occupied) + " occupied, " +
         std::to_string(c.unknown) + " unknown, " + std::to_string(c.free) + " free voxels";
}

}  // namespace qnav

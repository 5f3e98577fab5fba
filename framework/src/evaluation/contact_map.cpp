#include "qnav/evaluation/contact_map.hpp"

#include "qnav/planning/map_safety.hpp"

namespace qnav {

ContactMap map_at_contact(const OccupancyMap& map, const Eigen::Vector3d& p, double radius) {
  ContactMap out;
  for_each_voxel_in_reach(map, p, radius, [&](const Eigen::Vector3i&, VoxelState s) {
    out.occupied += s == VoxelState::occupied;
    out.unknown += s == VoxelState::unknown;
    out.free += s == VoxelState::free;
    return true;
  });
  return out;
}

std::string describe(const ContactMap& c) {
  return "the map within the body radius of the contact: " + std::to_string(c.occupied) + " occupied, " +
         std::to_string(c.unknown) + " unknown, " + std::to_string(c.free) + " free voxels";
}

}  // namespace qnav

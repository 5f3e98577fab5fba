#pragma once
// What the agent's own occupancy map held where its body met the true geometry (evaluator
// side, after a collision): the voxels whose boxes reach within the body radius of the final
// position, by state. No occupied voxel there means the map did not have that surface (never
// seen, or cleared again by later rays); the planners keep radius + margin from every occupied
// voxel box, so a collision with occupied voxels in reach is a tracking or a fallback fault.
#include <string>

#include <Eigen/Core>

#include "qnav/stages/occupancy_map.hpp"

namespace qnav {

struct ContactMap {
  int occupied = 0, unknown = 0, free = 0;
};

ContactMap map_at_contact(const OccupancyMap& map, const Eigen::Vector3d& position, double radius);
// "the map within the body radius of the contact: 0 occupied, 3 unknown, 120 free voxels"
std::string describe(const ContactMap& contact);

}  // namespace qnav

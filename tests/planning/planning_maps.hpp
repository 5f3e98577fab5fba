#pragma once
// Hand-built occupancy maps for the trajectory tests (test doubles over TestGrid): a room of
// known free space 0..W x 0..D x 0..H with walls around it, plus what each scene adds.
#include "exploration/test_grid.hpp"

namespace qnav::test {

// A closed room: free inside [0, size], occupied shell one voxel thick outside it.
inline void free_room(TestGrid& g, const Eigen::Vector3d& size) {
  const double r = g.resolution();
  g.set(Eigen::Vector3d(-r, -r, -r), size + Eigen::Vector3d::Constant(r), VoxelState::occupied);
  g.set(Eigen::Vector3d::Zero(), size, VoxelState::free);
}

// 8 x 4 x 2.5 m room split at x = 4 by a wall 0.2 m thick with no opening below y = 4 except
// where `doorway_width` > 0: then a gap of that width centred at y = 2 (full height).
inline void wall_room(TestGrid& g, double doorway_width) {
  free_room(g, Eigen::Vector3d(8, 4, 2.5));
  g.set(Eigen::Vector3d(3.9, 0, 0), Eigen::Vector3d(4.1, 4, 2.5), VoxelState::occupied);
  if (doorway_width > 0)
    g.set(Eigen::Vector3d(3.9, 2 - doorway_width / 2, 0), Eigen::Vector3d(4.1, 2 + doorway_width / 2, 2.5),
          VoxelState::free);
}

// 8 x 6 x 2.5 m room with floor-to-ceiling pillars (0.4 x 0.4 m) on a 1.6 m grid, offset so
// that a straight line from (0.5, 3, 1.2) to (7.5, 3, 1.2) hits some of them.
inline void cluttered_room(TestGrid& g) {
  free_room(g, Eigen::Vector3d(8, 6, 2.5));
  for (double x = 1.6; x < 7.5; x += 1.6)
    for (double y = 1.0; y < 5.5; y += 1.0) {
      const double dy = (static_cast<int>(x / 1.6) % 2) ? 0.0 : 0.5;
      g.set(Eigen::Vector3d(x - 0.2, y - 0.2 + dy, 0), Eigen::Vector3d(x + 0.2, y + 0.2 + dy, 2.5), VoxelState::occupied);
    }
}

}  // namespace qnav::test

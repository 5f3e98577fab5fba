#pragma once
// Where the body may be on the online occupancy map: a point is passable when no occupied voxel
// (and, unless allowed, no unknown one) reaches within the body radius + margin of it, each voxel
// taken as its whole box (the mapped surface may lie anywhere inside it), not as its centre.
// Every voxel of that ball is tested, so a wall one voxel thin cannot slip between samples.
#include <functional>

#include "qnav/planning/grid_search.hpp"
#include "qnav/stages/occupancy_map.hpp"

namespace qnav {

struct MapSafety {
  double radius = 0.25;           // body radius + margin, metres, from voxel boxes
  bool unknown_is_free = false;   // optimistic planning through unseen space
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  double free_start_radius = 0.3; // unknown counts as free this close to the start (the body is there)
  double min_z = -1e9, max_z = 1e9;  // flying band, world z
};

// Calls visit(key, state) for every voxel whose box (not its centre) reaches within `radius`
// of `p`, until it returns false. The ball test of body_class; the evaluator's look at the
// map after a collision (contact_map.hpp) counts the same voxels.
void for_each_voxel_in_reach(const OccupancyMap& map, const Eigen::Vector3d& p, double radius,
                             const std::function<bool(const Eigen::Vector3i&, VoxelState)>& visit);

enum class BodyClass { clear, touches_unknown, blocked };
// What the ball of `radius` around `p` touches: an occupied voxel's box (blocked), else an unknown one's.
BodyClass body_class(const OccupancyMap& map, const Eigen::Vector3d& p, double radius);

bool body_fits(const OccupancyMap& map, const Eigen::Vector3d& p, const MapSafety& safety);
Passable map_passable(const OccupancyMap& map, const GridShape& grid, const MapSafety& safety);
// A grid over what the map knows plus `a` and `b`, grown by `margin` metres.
GridShape planning_grid(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double margin);

}  // namespace qnav

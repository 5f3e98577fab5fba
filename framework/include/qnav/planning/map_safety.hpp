#pragma once
// Where the body may be on the online occupancy map: a voxel is passable when the body sphere
// around its centre touches no occupied voxel and (unless allowed) no unknown one. Sampled at
// the centre and 32 points on spheres of the body radius and half of it: exact enough at the
// map's 0.1 m resolution, and cheap enough to test for every voxel an A* search expands.
#include "qnav/planning/grid_search.hpp"
#include "qnav/stages/occupancy_map.hpp"

namespace qnav {

struct MapSafety {
  double radius = 0.3;            // body radius + margin, metres
  bool unknown_is_free = false;   // optimistic planning through unseen space
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  double free_start_radius = 0.3; // unknown counts as free this close to the start (the body is there)
  double min_z = -1e9, max_z = 1e9;  // flying band, world z
};

bool body_fits(const OccupancyMap& map, const Eigen::Vector3d& p, const MapSafety& safety);
Passable map_passable(const OccupancyMap& map, const GridShape& grid, const MapSafety& safety);
// A grid over what the map knows plus `a` and `b`, grown by `margin` metres.
GridShape planning_grid(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double margin);

}  // namespace qnav

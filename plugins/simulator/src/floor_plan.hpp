#pragma once
// Floor plans: a rectangle of the sampled area split recursively into rooms (each split line
// is an interior wall), doorways on shared walls so that every room is reachable.
#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "qnav/sim/apartment_generator.hpp"

namespace qnav::sim {

// An axis-aligned wall centre line: along x at y = coord (along_x) or along y at x = coord.
struct WallLine {
  bool along_x = true;
  double coord = 0, from = 0, to = 0;
};

struct FloorPlan {
  std::vector<Eigen::AlignedBox2d> rooms;  // outer rectangles (wall centre lines)
  std::vector<WallLine> walls;
  std::vector<Doorway> doorways;
  double ceiling = 2.7;
  Eigen::AlignedBox2d outline;
};

FloorPlan make_floor_plan(const ApartmentOptions& options, std::mt19937_64& rng);

}  // namespace qnav::sim

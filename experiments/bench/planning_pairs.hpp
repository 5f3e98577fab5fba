#pragma once
// The 5 m planning pairs of the planning benchmarks (planning/hybrid_astar, planning/full): on
// the voxel_grid map of the whole recorded flight, from each distinct recorded pose up to three
// known-free goals 4.8 .. 5.2 m away at the same height (nearest 5 m first, 3 m apart) that
// geometric A* on the body check connects with a path at most 1.25 times the straight distance.
#include <memory>
#include <vector>

#include "qnav/planning/map_safety.hpp"
#include "qnav/stages/occupancy_map.hpp"

namespace qnav::bench {

struct Pair {
  Eigen::Vector3d start, goal;
  MapSafety safety;     // body radius + 0.1 m, unknown space blocked, the exploration flying band
  bool detour = false;  // the straight segment is blocked
};

struct Scenario {
  std::unique_ptr<OccupancyMap> map;
  std::vector<Pair> pairs;
};

// Built once (untimed), independently of any planner under test.
const Scenario& planning_pairs();

}  // namespace qnav::bench

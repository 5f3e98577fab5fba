#pragma once
// The true geometry as a voxel grid, for the benchmark itself (never for the navigation loop):
// which voxels the quadrotor body can occupy, the success region around a goal instance, the
// geodesic distance field to it (the optimal path length L of an episode), and the top-down
// picture of the scene.
#include <vector>

#include "qnav/ground_truth.hpp"
#include "qnav/planning/grid_search.hpp"
#include "qnav/sim/renderer.hpp"
#include "qnav/sim/scene.hpp"

namespace qnav::sim {

struct TrueMapOptions {
  double resolution = 0.1;  // paper: A* at 0.1 m
  double clearance = 0.3;   // body radius + margin a voxel centre must keep from every surface
  double min_height = 0.25; // lowest flyable voxel centre above the floor
};

class TrueMap {
 public:
  TrueMap(const Scene& scene, const Renderer& renderer, const TrueMapOptions& options);

  const GridShape& grid() const { return grid_; }
  // The body fits at this voxel centre.
  bool free(const Eigen::Vector3i& c) const { return grid_.contains(c) && clearance_[grid_.index(c)] >= min_clearance_; }
  float clearance(const Eigen::Vector3i& c) const { return clearance_[grid_.index(c)]; }
  Passable passable() const {
    return [this](const Eigen::Vector3i& c) { return free(c); };
  }
  TopDownMap top_down() const { return top_down_; }
  size_t free_count() const;
  // Voxel centres of the free space (not inside any surface, between the floor and the ceiling
  // margins) 6-connected to `from`'s voxel: what an explorer could observe.
  std::vector<Eigen::Vector3d> free_space_from(const Eigen::Vector3d& from) const;

 private:
  GridShape grid_;
  std::vector<float> clearance_;  // distance from each voxel centre to the nearest surface (capped)
  float min_clearance_;
  TopDownMap top_down_;
};

// Success poses of an instance: free voxels within `success_distance` of its box from which the
// instance is in line of sight inside the camera's vertical field of view.
struct GoalRegion {
  int instance = -1;
  std::vector<Eigen::Vector3i> cells;
  std::vector<float> field;  // geodesic distance to the nearest success voxel
};

GoalRegion make_goal_region(const TrueMap& map, const Renderer& renderer, const ObjectInstance& instance,
                            double success_distance, double vfov_deg);

}  // namespace qnav::sim

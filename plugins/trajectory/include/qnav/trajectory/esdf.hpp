#pragma once
// Euclidean signed distance field over the planning window of the online occupancy map (FUEL's
// and EGO-Planner's ESDF; the B-spline optimiser's distance term and collision checks use it).
// Computed exactly over a box of voxels by separable 1-D distance transforms (Felzenszwalb &
// Huttenlocher, "Distance Transforms of Sampled Functions"): positive outside obstacles,
// negative inside them.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "qnav/planning/grid_search.hpp"
#include "qnav/stages/occupancy_map.hpp"

namespace qnav {

struct EsdfOptions {
  double max_distance = 2.0;        // distances are capped at this, metres (the window need not be bigger)
  bool unknown_is_occupied = false; // unknown voxels count as obstacles
};

class Esdf {
 public:
  // Computes the field over the voxels of `map` inside `window` (grown to whole voxels).
  void compute(const OccupancyMap& map, const Eigen::AlignedBox3d& window, const EsdfOptions& options = {});
  // Trilinearly interpolated signed distance at `p`, metres; outside the window the nearest
  // window voxel's value. With `gradient`, also its gradient (zero where the field is flat).
  double distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient = nullptr) const;
  // The value stored for one voxel of grid() (voxel centre), metres.
  double voxel_distance(const Eigen::Vector3i& cell) const;
  const GridShape& grid() const { return grid_; }
  bool empty() const { return values_.empty(); }

 private:
  GridShape grid_;
  std::vector<float> values_;
  EsdfOptions options_;
};

}  // namespace qnav

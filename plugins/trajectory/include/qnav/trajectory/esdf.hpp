#pragma once
// Euclidean signed distance field over the planning window of the online occupancy map (FUEL's
// and EGO-Planner's ESDF; the B-spline optimiser's distance term and collision checks use it).
// Computed exactly over a box of voxels by separable 1-D distance transforms (Felzenszwalb &
// Huttenlocher, "Distance Transforms of Sampled Functions"): positive outside obstacles,
// negative inside them.
//
// Values, at voxel centres (metres, capped at EsdfOptions::max_distance):
//   a voxel that is not an obstacle: + the distance from its centre to the nearest obstacle
//     voxel centre of the window (>= one resolution);
//   an obstacle voxel: - the distance from its centre to the nearest non-obstacle voxel centre
//     of the window (<= minus one resolution).
// Both halves are exact, so interpolating between a free voxel (+res) and the obstacle voxel
// next to it (-res) crosses zero on their shared face, the obstacle's surface. (FUEL's SDFMap
// shifts the negative half by +res instead, putting the zero at the obstacle voxel's centre.)
// Only voxels inside the window count: voxels outside it are treated as not-obstacle (an
// obstacle there is not seen) and not as free space either.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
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
  // One parabola of the 1-D transform's lower envelope (an implementation detail).
  struct HullPiece {
    std::int64_t h, zn, zd;
    std::int32_t v;
  };

  // Computes the field over the voxels of `map` inside `window` (grown to whole voxels: every
  // voxel the box overlaps with positive volume). Throws qnav::Error, naming the value, for a
  // non-finite, empty or flat window, a window of more than 1e8 voxels (or 16384 along one
  // axis), a non-positive or non-finite max_distance, or a map resolution that is not positive.
  // Buffers are kept between calls: recomputing a window of the same size allocates nothing.
  void compute(const OccupancyMap& map, const Eigen::AlignedBox3d& window, const EsdfOptions& options = {});
  // Trilinearly interpolated signed distance at `p`, metres; outside the window the nearest
  // window voxel's value. With `gradient`, also its gradient (zero where the field is flat).
  // Exactly: the coordinates of `p` are clamped to the box of window voxel centres, and the
  // gradient's component along a clamped axis is zero (the field is extended as a constant).
  // Exact at voxel centres; the gradient is that of the interpolation, so it jumps at the
  // faces of the cells between voxel centres. A non-finite `p` gives NaN (and a NaN gradient).
  // No allocation, no virtual call; throws qnav::Error only before the first compute().
  double distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient = nullptr) const;
  // The value stored for one voxel of grid() (voxel centre), metres. Throws qnav::Error for a
  // cell outside grid().
  double voxel_distance(const Eigen::Vector3i& cell) const;
  // The voxels computed: cell c is the map voxel with key floor(grid().origin / resolution) + c.
  const GridShape& grid() const { return grid_; }
  // The window grown to whole voxels (what grid() covers), metres.
  Eigen::AlignedBox3d bounds() const;
  // The options of the last compute().
  const EsdfOptions& options() const { return options_; }
  bool empty() const { return values_.empty(); }

 private:
  // Squared distance transform (voxel units) of sq_ along `axis` (y or z), in place, over the
  // box of `count` cells from cell `lo`; values above `keep` become "no site".
  void transform_axis(int axis, std::int32_t keep, const Eigen::Vector3i& lo, const Eigen::Vector3i& count);
  // Fills sq_ over that box with the squared distance (voxel units) from each voxel to the
  // nearest voxel of the box whose obstacle_ flags equal `site_flags`, where that is at most
  // `keep` (beyond the cap otherwise).
  void squared_distances(std::uint8_t site_flags, std::int32_t keep, const Eigen::Vector3i& lo,
                         const Eigen::Vector3i& count);
  // Flags the voxels with a face neighbour of the other kind (obstacle / not) in the window;
  // returns the number of obstacle voxels without one (the interior).
  size_t mark_boundary();
  // An upper bound (voxels) on the depth of the interior obstacle voxels, and their bounding box.
  int interior_depth_bound(size_t interior, int radius, Eigen::Vector3i& lo, Eigen::Vector3i& hi) const;

  GridShape grid_;
  std::vector<float> values_;
  EsdfOptions options_;
  double inv_resolution_ = 10.0;
  // Scratch kept between compute() calls (the planner keeps the object).
  std::vector<std::uint8_t> obstacle_;  // per voxel: obstacle, boundary flags
  std::vector<std::int32_t> sq_;        // squared distances, voxel units
  std::vector<std::int32_t> line_d_, tile_in_, tile_out_;
  std::vector<HullPiece> hull_;
  std::vector<float> roots_;  // metres of squared voxel distances 0 .. root_keep_ (+ the cap)
  std::int32_t root_keep_ = -1;
  double root_resolution_ = 0.0;
  float root_cap_ = 0.0f;
};

}  // namespace qnav

#pragma once
// Shortest paths on 3D voxel grids, 26-connected with Euclidean step costs: A* between two
// voxels, and multi-source Dijkstra distance fields (the geodesic distance from every voxel to
// a goal region). Used for the optimal path length L of episodes, the oracle, and the planners
// that search the online occupancy map.
#include <Eigen/Core>
#include <functional>
#include <limits>
#include <vector>

namespace qnav {

// A box of voxels: `dims` cells of size `resolution`, cell (0,0,0) has its minimum corner at `origin`.
struct GridShape {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double resolution = 0.1;
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();

  size_t size() const { return static_cast<size_t>(dims.x()) * dims.y() * dims.z(); }
  bool contains(const Eigen::Vector3i& c) const {
    return (c.array() >= 0).all() && (c.array() < dims.array()).all();
  }
  size_t index(const Eigen::Vector3i& c) const {
    return (static_cast<size_t>(c.z()) * dims.y() + c.y()) * dims.x() + c.x();
  }
  Eigen::Vector3i cell(size_t index) const {
    const int x = static_cast<int>(index % dims.x());
    const int y = static_cast<int>((index / dims.x()) % dims.y());
    const int z = static_cast<int>(index / (static_cast<size_t>(dims.x()) * dims.y()));
    return {x, y, z};
  }
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const {
    return ((p - origin) / resolution).array().floor().cast<int>();
  }
  Eigen::Vector3d center(const Eigen::Vector3i& c) const { return origin + (c.cast<double>().array() + 0.5).matrix() * resolution; }
};

using Passable = std::function<bool(const Eigen::Vector3i&)>;
constexpr float kUnreachable = std::numeric_limits<float>::infinity();

// Geodesic distance (metres) from the nearest source to every voxel through passable voxels;
// kUnreachable where none leads.
std::vector<float> distance_field(const GridShape& grid, const std::vector<Eigen::Vector3i>& sources,
                                  const Passable& passable);

// Walks down a distance field from `start` to a source; empty if `start` is unreachable.
std::vector<Eigen::Vector3i> descend(const GridShape& grid, const std::vector<float>& field, const Eigen::Vector3i& start);

struct AStarResult {
  std::vector<Eigen::Vector3i> cells;  // start ... goal (or the closest reached cell); empty if none
  double length = 0.0;                 // metres along the cells
  size_t expansions = 0;
  bool reached = false;                // cells end at the goal
};

// A* from `start` to `goal` (the start cell is not tested: the body is there). Gives up after
// `max_expansions`.
// With `partial`, an unreachable goal yields the path to the expanded cell nearest to it
// (exploration planners fly towards a frontier they cannot reach yet and look again).
AStarResult astar(const GridShape& grid, const Eigen::Vector3i& start, const Eigen::Vector3i& goal,
                  const Passable& passable, size_t max_expansions = 2000000, bool partial = false);

// Removes intermediate cells while every voxel the straight segment between kept points
// crosses is passable, giving a shorter polyline through the same free space.
std::vector<Eigen::Vector3d> shortcut_path(const GridShape& grid, const std::vector<Eigen::Vector3i>& cells,
                                           const Passable& passable);

// The same with a test on the continuous segment: `point_ok` is asked every `step` metres.
std::vector<Eigen::Vector3d> shortcut_path(const GridShape& grid, const std::vector<Eigen::Vector3i>& cells,
                                           const std::function<bool(const Eigen::Vector3d&)>& point_ok, double step);

// Length of a polyline.
double polyline_length(const std::vector<Eigen::Vector3d>& points);

}  // namespace qnav

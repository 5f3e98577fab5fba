#pragma once
// Safe A* on the online map ("Action Node Set Update": D_i of Eq. 3 / Eq. 4 and the action-node
// to observation-node edge weights). 26-connected, Euclidean step costs, on the map inflated by
// the body radius + margin: a cell is blocked when the body sphere at its centre touches an
// occupied voxel; one touching unknown space is blocked or costs `unknown_cost` times more.
//
// Scoring hundreds of viewpoints per decision asks for one path length each, so the distances
// come from a single Dijkstra field grown from the current pose (stopped once every requested
// target is settled or beyond max_distance), and the classification of cells is cached across
// decisions, invalidated only where the map changed.
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <vector>

#include "qnav/stages/occupancy_map.hpp"

namespace qnav::exploration {

struct SafePathOptions {
  double radius = 0.3;          // body radius + margin, m
  double cell = 0.2;            // lattice spacing, m (a multiple of the map resolution)
  double min_z = 0.4, max_z = 2.2;  // flying band, world z
  bool unknown_blocked = true;  // false: cells touching unknown space cost unknown_cost per metre
  double unknown_cost = 4.0;
  double free_start_radius = 0.3;  // unknown counts as free this close to the start (the body is there)
  // A start whose own cell is blocked (the drone is already too near something: under a table
  // after a low inspection, tracking error) may leave through blocked cells whose centre is
  // free space, this close to it and at escape_cost per metre; the planner decides how it flies
  // out. Without it every node is unreachable and the episode ends with no action nodes.
  double escape_radius = 1.0;
  double escape_cost = 4.0;
  double max_distance = 40.0;   // the field stops growing here, m
  // Grow a field with targets as A* towards their bounding box (the heuristic: the distance to
  // that box, which no path can beat) instead of evenly in all directions. The targets'
  // distances are the same up to float rounding, far fewer cells are settled, and a cell that
  // is not a target may be left unsettled. For callers that read the targets only (the tour's
  // lengths between viewpoints, where unknown space is free and an even field floods it).
  bool goal_directed = false;
  Eigen::Vector2d extent{30.0, 30.0};  // x, y size of the cached lattice, centred on the first start
};

enum class CellClass : std::uint8_t { untested = 0, clear, unknown, blocked };

class SafePathField {
 public:
  explicit SafePathField(const SafePathOptions& options);
  void reset();

  // Allocates the lattice (centred on `centre` the first time) and forgets the classification
  // of the cells the map changed since the last call. update() does this too.
  void sync(const OccupancyMap& map, const Eigen::Vector3d& centre);
  // The lattice cell centre of `p` (cells are aligned with the map's voxels): node positions
  // are snapped to it so that the cell the field settles is the cell that was checked.
  Eigen::Vector3d snap(const Eigen::Vector3d& p) const { return allocated() ? center(cell_of(p)) : p; }
  // The cached class of p's lattice cell (blocked outside the lattice); call sync() first.
  CellClass cell_class_at(const OccupancyMap& map, const Eigen::Vector3d& p);

  // Re-classifies what changed in the map since the last call and grows the field from
  // `start` until every target cell is settled (all reachable cells when `targets` is empty).
  void update(const OccupancyMap& map, const Eigen::Vector3d& start, const std::vector<Eigen::Vector3d>& targets);

  // Path length from the start of the last update, m; infinity when unreachable or not settled.
  double distance(const Eigen::Vector3d& p) const;
  // The cell path from the start to `p` (empty when unreachable), as cell centres.
  std::vector<Eigen::Vector3d> path_to(const Eigen::Vector3d& p) const;
  // The body fits at `p` (the cell is clear, or touches unknown space where that is allowed).
  bool passable(const OccupancyMap& map, const Eigen::Vector3d& p);
  // The class of the body at exactly `p`, not cached.
  CellClass classify(const OccupancyMap& map, const Eigen::Vector3d& p) const;

  // Bounded A* between two points on the same cached lattice (edge weights between action
  // nodes and observation nodes); infinity when no path within `max_expansions`.
  double astar_length(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                      size_t max_expansions = 20000);

  const SafePathOptions& options() const { return options_; }
  size_t settled_cells() const { return settled_; }

  // An open cell of the Dijkstra and A* searches: ties broken by index, so the order is total.
  struct HeapItem {
    float key;
    std::uint32_t index;
    bool operator>(const HeapItem& o) const { return key > o.key || (key == o.key && index > o.index); }
    bool operator<(const HeapItem& o) const { return key < o.key || (key == o.key && index < o.index); }
  };

 private:
  bool allocated() const { return !class_.empty(); }
  void allocate(const OccupancyMap& map, const Eigen::Vector3d& centre);
  bool inside(const Eigen::Vector3i& c) const { return (c.array() >= 0).all() && (c.array() < dims_.array()).all(); }
  size_t index(const Eigen::Vector3i& c) const {
    return (static_cast<size_t>(c.z()) * dims_.y() + c.y()) * dims_.x() + c.x();
  }
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const;
  Eigen::Vector3d center(const Eigen::Vector3i& c) const;
  CellClass cell_class(const OccupancyMap& map, const Eigen::Vector3i& c);
  void invalidate(const Eigen::AlignedBox3d& box);
  // Step cost factor of entering a cell (infinity: blocked).
  float cost_factor(const OccupancyMap& map, const Eigen::Vector3i& c);

  SafePathOptions options_;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<CellClass> class_;
  std::vector<float> dist_;
  std::vector<std::uint32_t> run_of_;   // dist_ is current where run_of_ == run_
  std::vector<std::uint32_t> done_of_;  // ... and final (settled) where done_of_ == run_
  // update()'s open set, kept between fields: a bucket queue (buckets one cell wide, sorted
  // when reached), popped in exactly the (key, index) order of a binary heap.
  std::vector<std::vector<HeapItem>> buckets_;
  std::vector<std::uint32_t> target_of_;  // a target of the current field not settled yet where == run_
  std::vector<std::int32_t> parent_;    // index of the predecessor step (-1 at the start)
  std::uint32_t run_ = 0;
  std::uint64_t map_updates_seen_ = 0;
  Eigen::Vector3d start_ = Eigen::Vector3d::Zero();
  size_t settled_ = 0;
};

}  // namespace qnav::exploration

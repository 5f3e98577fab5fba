#pragma once
// Frontiers of the online 3D occupancy map ("Action Node Set Update", exploration nodes):
// frontier voxels are known-free voxels with an unknown 6-neighbour, kept incrementally (only
// the region the map reports as changed is re-examined), grouped by Euclidean clustering
// (PCL), with tiny clusters dropped and large ones split by PCA until every cell lies within
// max_extent of its cluster's mean (FUEL's rule), and a down-sampled set of cells per cluster
// that viewpoints must cover. Fully 3D: frontiers above and below the drone count.
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <unordered_set>
#include <vector>

#include "qnav/stages/occupancy_map.hpp"

namespace qnav::exploration {

struct KeyHash {
  size_t operator()(const Eigen::Vector3i& k) const {
    return (static_cast<size_t>(static_cast<std::uint32_t>(k.x())) * 73856093u) ^
           (static_cast<size_t>(static_cast<std::uint32_t>(k.y())) * 19349663u) ^
           (static_cast<size_t>(static_cast<std::uint32_t>(k.z())) * 83492791u);
  }
};
using KeySet = std::unordered_set<Eigen::Vector3i, KeyHash>;

// Frontier voxels between min_z and max_z (world), updated from the map's changed region.
class FrontierVoxels {
 public:
  FrontierVoxels(double min_z, double max_z) : min_z_(min_z), max_z_(max_z) {}
  void reset();
  // Re-examines the voxels changed since the last call (the map's changed voxels and their
  // neighbours, or its whole changed region); returns the box examined (empty: none).
  Eigen::AlignedBox3d update(const OccupancyMap& map);
  const KeySet& cells() const { return cells_; }
  bool contains(const Eigen::Vector3i& k) const { return cells_.count(k) > 0; }

 private:
  void examine(const OccupancyMap& map, const Eigen::Vector3i& k, double res);
  double min_z_, max_z_;
  KeySet cells_;
  std::uint64_t seen_ = 0;
  std::vector<Eigen::Vector3i> changed_, to_examine_;
};

struct ClusteringOptions {
  double tolerance = 0.18;   // Euclidean cluster tolerance, m (> sqrt(3) voxels: 26-connected)
  int min_size = 20;         // smaller clusters are dropped, cells
  double max_extent = 2.0;   // split by PCA while a cell lies farther than this from the mean, m
  double sample_cell = 0.3;  // down-sampling of each cluster's cells for coverage, m
};

struct FrontierCluster {
  std::uint64_t id = 0;                 // stable while the cluster is unchanged
  std::uint64_t component = 0;          // the Euclidean cluster it is a PCA part of
  std::vector<Eigen::Vector3i> cells;   // voxel keys
  std::vector<Eigen::Vector3d> samples; // down-sampled cell centres
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::AlignedBox3d box;              // of the cell centres
};

// Clusters `cells` (voxel keys of a map with resolution `res`): PCL Euclidean clustering, then
// the PCA split, then down-sampling. Deterministic: the result does not depend on the order of
// `cells`. Ids are left 0; parts of one Euclidean cluster share `component` (0, 1, ...).
std::vector<FrontierCluster> cluster_frontier(std::vector<Eigen::Vector3i> cells, double res,
                                              const ClusteringOptions& options);

// Frontier voxels plus their clusters, both kept incrementally: clusters the changed region
// touches are dissolved and their cells re-clustered with the new frontier cells; the others
// keep their id (and whatever a generator cached for them).
class FrontierTracker {
 public:
  FrontierTracker(double min_z, double max_z, const ClusteringOptions& options)
      : voxels_(min_z, max_z), options_(options) {}
  void reset();
  // Returns the ids of the clusters created by this update (a re-clustered cluster whose cells
  // did not change keeps its id and is not among them).
  std::vector<std::uint64_t> update(const OccupancyMap& map);
  const std::map<std::uint64_t, FrontierCluster>& clusters() const { return clusters_; }
  const FrontierVoxels& voxels() const { return voxels_; }

 private:
  FrontierVoxels voxels_;
  ClusteringOptions options_;
  std::map<std::uint64_t, FrontierCluster> clusters_;
  std::uint64_t next_id_ = 1, next_component_ = 1;
};

}  // namespace qnav::exploration

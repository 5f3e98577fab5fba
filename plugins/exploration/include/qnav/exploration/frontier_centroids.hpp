#pragma once
// Frontier cluster centroids as action nodes: the paper's "w/o viewpoint generation" ablation
// and the Topo-metric baseline. Each cluster gives one node at its centroid (moved to the
// nearest cell where the body fits in known-free space, within search_radius), looking along
// the flight from the current pose; scored with Eq. 3 at that pose so any policy can use it.
#include <vector>

#include "qnav/exploration/frontier.hpp"
#include "qnav/exploration/observation_nodes.hpp"
#include "qnav/exploration/safe_path_field.hpp"
#include "qnav/exploration/viewpoint_scoring.hpp"
#include "qnav/exploration/visibility.hpp"
#include "qnav/types/pose.hpp"

namespace qnav::exploration {

struct FrontierCentroidOptions {
  ClusteringOptions clustering;
  double frontier_margin = 1.0;
  double search_radius = 1.0;  // how far a centroid may move to a cell where the body fits, m
  double min_distance = 0.5;   // centroids nearer than this to the drone give no node, m
  Frustum frustum;
  double ray_step = 8.0 * M_PI / 180;
  bool connect_observation_nodes = true;
  int spins = 4;               // with no node, turn 90° in place up to this many decisions in a row
  SafePathOptions path;
  ViewpointWeights weights;
};

class FrontierCentroids {
 public:
  // The observation layer its nodes connect to (the memory graph's, when the loop has one).
  ObservationNodes& observation_nodes() { return observations_; }
  explicit FrontierCentroids(const FrontierCentroidOptions& options);
  void reset();
  std::vector<ActionNode> generate(const OccupancyMap& map, const Pose& pose);
  const FrontierTracker& tracker() const { return tracker_; }

 private:
  FrontierCentroidOptions options_;
  FrontierTracker tracker_;
  SafePathField field_;
  InformationGain gain_;
  ObservationNodes observations_;
  std::vector<Eigen::Vector3d> offsets_;  // search offsets, nearest first
  int spins_ = 0;
};

}  // namespace qnav::exploration

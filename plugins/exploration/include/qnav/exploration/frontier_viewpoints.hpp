#pragma once
// Exploration action nodes (paper, "Action Node Set Update", Eq. 3). Per frontier cluster:
// candidate viewpoints from cylindrical sampling around it, kept only in known-free space
// where the body fits with its margin, each with the yaw candidates that see some of the
// cluster's down-sampled cells; scored S = λ_IG·IG + λ_yaw·|Δψ| − λ_path·D with IG the
// unknown voxels visible in the frustum (occlusion-aware) and D the safe A* length from the
// current pose; selected greedily by descending S until the configured fraction of the
// cluster's cells is covered. Candidates of a cluster are kept while the cluster is unchanged;
// D and Δψ are re-evaluated every decision, and the IG of the best few nodes is recomputed
// before they are offered.
#include <cstdint>
#include <map>
#include <unordered_map>
#include <vector>

#include "qnav/exploration/cylinder_sampling.hpp"
#include "qnav/exploration/frontier.hpp"
#include "qnav/exploration/observation_nodes.hpp"
#include "qnav/exploration/safe_path_field.hpp"
#include "qnav/exploration/viewpoint_scoring.hpp"
#include "qnav/exploration/visibility.hpp"
#include "qnav/types/action_node.hpp"
#include "qnav/types/pose.hpp"

namespace qnav::exploration {

// The scale IG enters Eq. 3 with. Raw voxel counts reach thousands, so with the paper's
// weights (λ_IG = 1, λ_path = 0.1 per metre) the path length hardly matters; the other two put
// IG on the scale of a few metres of path.
enum class GainScale {
  voxels,          // unknown voxels the rays reach (the count)
  frustum,         // that count over the count with every voxel unknown: in [0, 1]
  frontier_cells,  // the down-sampled frontier cells in view and line of sight (FUEL's gain)
};

struct FrontierViewpointOptions {
  ClusteringOptions clustering;
  CylinderSampling sampling;
  double frontier_margin = 1.0;   // frontiers count this far below and above the flight band, m
  double yaw_step = M_PI / 6;     // paper: 30°
  Frustum frustum;                // the camera: 90°x90°, max range
  double ray_step = 10.0 * M_PI / 180;  // IG ray spacing
  int max_positions = 8;          // per cluster, the positions seeing most of it get an IG
  double coverage_fraction = 0.8; // greedy selection stops once this much of a cluster is covered
  int max_per_cluster = 3;
  int min_gain = 10;              // viewpoints that would see fewer unknown voxels are dropped
  GainScale gain_scale = GainScale::frontier_cells;  // IG in S (and ActionNode::information): the exploration benchmark's choice
  int refresh_top = 3;            // the best nodes get a fresh IG before they are offered
  bool turn_in_place = true;      // also offer the current position with its best new yaw
  // A viewpoint the drone has already reached (a decision pose within looked_radius, m, and
  // looked_yaw, rad, of it) is not offered again (looked_radius 0: no such memory). Its IG is
  // a prediction; where taking the view revealed nothing (the unknown voxels it counts are out
  // of the sensor's reach or behind surfaces) the cluster keeps its cells and the same
  // viewpoint, at D = 0, would be offered at every decision: a policy that takes it flips
  // between two such yaws for the rest of the episode. Tight on purpose: a view from a little
  // farther or turned a little more sees other frontier cells (0.3 m and 15 deg left 8 of 30
  // learned-policy episodes with no node to fly to).
  double looked_radius = 0.1;
  double looked_yaw = 7.5 * M_PI / 180;
  // A cluster the drone has looked at from max_views decision poses (within the sampling ring's
  // outer radius + 0.5 m of its centroid, the centroid in the camera's frustum) and that is
  // still a frontier is given up, whatever its id: what is unknown next to it cannot be seen
  // from where the drone may fly (under furniture, above a wardrobe), and a policy that keeps
  // choosing it flies back to it for the rest of the episode. 0: never given up.
  int max_views = 0;
  bool connect_observation_nodes = true;
  SafePathOptions path;           // also gives the flight band (min_z, max_z)
  ViewpointWeights weights;
};

struct ViewpointCandidate {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  int gain = 0;                   // IG
  std::uint64_t evaluated_at = 0; // the map's update_count() when IG was computed
  std::vector<int> covers;        // indices into the cluster's samples
};

class FrontierViewpoints {
 public:
  // The observation layer its nodes connect to (the memory graph's, when the loop has one).
  ObservationNodes& observation_nodes() { return observations_; }
  explicit FrontierViewpoints(const FrontierViewpointOptions& options);
  void reset();
  // One decision: update frontiers and clusters, (re)generate candidates of changed clusters,
  // score and select. `pose` is the current camera pose.
  std::vector<ActionNode> generate(const OccupancyMap& map, const Pose& pose);

  const FrontierTracker& tracker() const { return tracker_; }
  SafePathField& path_field() { return field_; }
  size_t candidate_count() const;
  const FrontierViewpointOptions& options() const { return options_; }

 private:
  std::vector<ViewpointCandidate> make_candidates(const OccupancyMap& map, const FrontierCluster& cluster);
  // IG of a candidate on the configured scale.
  double scaled_gain(const OccupancyMap& map, int voxels, size_t frontier_cells);

  FrontierViewpointOptions options_;
  FrontierTracker tracker_;
  SafePathField field_;
  InformationGain gain_;
  int unknown_world_gain_ = 0;    // the frustum scale, computed at the first decision
  ObservationNodes observations_;
  std::map<std::uint64_t, std::vector<ViewpointCandidate>> candidates_;  // per cluster id
  // The pose of every decision of this episode, by cell of side looked_radius.
  std::unordered_map<Eigen::Vector3i, std::vector<Pose>, KeyHash> looked_;
  std::vector<Pose> decisions_;  // every decision pose of this episode (max_views)
  bool given_up(const FrontierCluster& cluster) const;
  bool view_taken(const Eigen::Vector3d& position, double yaw) const;
};

}  // namespace qnav::exploration

#pragma once
// Object-inspection viewpoints: the geometry of the paper's shortcut action nodes (Eq. 4).
// Around a suspected goal object's 3D box, samples on rings r_min ... r_max from the box's
// footprint (footprint_ring_samples; or, with footprint_rings false, circles about its centre
// r beyond its horizontal half-diagonal), at heights around its centre, that keep the safety
// margin from the box and fit the body in known-free space, each looking at the box centre;
// scored S = λ_cov·Cov + λ_yaw·|Δψ| − λ_path·D with Cov the visible fraction of the box
// surface (occlusion-aware against the map). The best max_nodes per object become nodes.
#include <vector>

#include "qnav/exploration/cylinder_sampling.hpp"
#include "qnav/exploration/observation_nodes.hpp"
#include "qnav/exploration/safe_path_field.hpp"
#include "qnav/exploration/viewpoint_scoring.hpp"
#include "qnav/exploration/visibility.hpp"
#include "qnav/stages/node_generator.hpp"
#include "qnav/types/pose.hpp"

namespace qnav::exploration {

struct ObjectViewpointOptions {
  CylinderSampling sampling{0.6, 1.1, 0.5, 0.5};  // radii beyond the box's footprint (or half-diagonal)
  // Rings at a fixed distance from the footprint (true) or circles about the box centre beyond
  // its half-diagonal (false, the earlier sampling: in front of a long bookcase they lie
  // beyond the stop's reach).
  bool footprint_rings = true;
  double safety_margin = 0.5;    // viewpoints stay at least this far from the box, m
  Frustum frustum;
  double surface_spacing = 0.1;  // box surface sampling for Cov, m
  bool unknown_occludes = false;
  double min_coverage = 0.05;
  int max_nodes = 3;             // per object
  bool connect_observation_nodes = true;
  SafePathOptions path;
  ViewpointWeights weights;
};

struct InspectionCandidate {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  double coverage = 0.0;  // Cov
};

class ObjectViewpoints {
 public:
  // The observation layer its nodes connect to (the memory graph's, when the loop has one).
  ObservationNodes& observation_nodes() { return observations_; }
  explicit ObjectViewpoints(const ObjectViewpointOptions& options);
  void reset();
  // Candidates for one box (no path lengths): the sampling, the safety and clearance filters and Cov.
  std::vector<InspectionCandidate> candidates(const OccupancyMap& map, const Eigen::AlignedBox3d& box);
  std::vector<ActionNode> generate(const OccupancyMap& map, const Pose& pose, const std::vector<SuspectedObject>& objects);
  SafePathField& path_field() { return field_; }

 private:
  ObjectViewpointOptions options_;
  SafePathField field_;
  ObservationNodes observations_;
};

}  // namespace qnav::exploration

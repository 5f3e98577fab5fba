#include "qnav/exploration/object_viewpoints.hpp"

#include <algorithm>
#include <cmath>

namespace qnav::exploration {

namespace {
double box_distance(const Eigen::AlignedBox3d& b, const Eigen::Vector3d& p) {
  return (p - p.cwiseMax(b.min()).cwiseMin(b.max())).norm();
}
}  // namespace

ObjectViewpoints::ObjectViewpoints(const ObjectViewpointOptions& o) : options_(o), field_(o.path) {}

void ObjectViewpoints::reset() {
  field_.reset();
  observations_.reset();
}

std::vector<InspectionCandidate> ObjectViewpoints::candidates(const OccupancyMap& map, const Eigen::AlignedBox3d& box) {
  std::vector<InspectionCandidate> out;
  if (box.isEmpty() || !box.min().allFinite() || !box.max().allFinite()) return out;
  const BoxCoverage coverage(box, options_.surface_spacing);
  const Eigen::Vector3d c = box.center();
  std::vector<Eigen::Vector3d> samples;
  if (options_.footprint_rings) {
    samples = footprint_ring_samples(box, options_.sampling);
  } else {
    const double half = 0.5 * Eigen::Vector2d(box.sizes().x(), box.sizes().y()).norm();
    CylinderSampling s = options_.sampling;
    s.r_min += half;
    s.r_max += half;
    samples = cylinder_samples(c, s);
  }
  for (const Eigen::Vector3d& sample : samples) {
    const Eigen::Vector3d p = field_.snap(sample);
    if (p.z() < options_.path.min_z || p.z() > options_.path.max_z) continue;
    if (box_distance(box, p) < options_.safety_margin) continue;  // never inside the safety margin
    if (field_.cell_class_at(map, p) != CellClass::clear) continue;
    const double yaw = std::atan2(c.y() - p.y(), c.x() - p.x());  // look at the object
    const double cov = coverage.evaluate(map, p, yaw, options_.frustum, options_.unknown_occludes);
    if (cov < options_.min_coverage) continue;
    out.push_back({p, yaw, cov});
  }
  return out;
}

std::vector<ActionNode> ObjectViewpoints::generate(const OccupancyMap& map, const Pose& pose,
                                                   const std::vector<SuspectedObject>& objects) {
  std::vector<ActionNode> nodes;
  observations_.add(pose.position);
  field_.sync(map, pose.position);
  if (objects.empty()) return nodes;
  std::vector<std::vector<InspectionCandidate>> per_object;
  std::vector<Eigen::Vector3d> targets;
  for (const auto& o : objects) {
    per_object.push_back(candidates(map, o.box));
    for (const auto& c : per_object.back()) targets.push_back(c.position);
  }
  field_.update(map, pose.position, targets);
  const double yaw_now = pose.yaw();
  for (size_t k = 0; k < objects.size(); ++k) {
    std::vector<ActionNode> mine;
    for (const auto& c : per_object[k]) {
      const double d = field_.distance(c.position);
      if (!std::isfinite(d)) continue;
      ActionNode n;
      n.kind = ActionNode::Kind::shortcut;
      n.viewpoint.position = c.position;
      n.viewpoint.yaw = c.yaw;
      n.viewpoint.score = options_.weights.inspection(c.coverage, yaw_change(yaw_now, c.yaw), d);
      n.information = c.coverage;
      n.path_length = d;
      n.cluster = objects[k].object_node >= 0 ? objects[k].object_node : static_cast<int>(k);
      mine.push_back(n);
    }
    std::stable_sort(mine.begin(), mine.end(),
                     [](const ActionNode& a, const ActionNode& b) { return a.viewpoint.score > b.viewpoint.score; });
    if (static_cast<int>(mine.size()) > options_.max_nodes) mine.resize(options_.max_nodes);
    nodes.insert(nodes.end(), mine.begin(), mine.end());
  }
  if (options_.connect_observation_nodes) observations_.connect(nodes, map, field_);
  return nodes;
}

}  // namespace qnav::exploration

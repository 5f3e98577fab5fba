#include "qnav/exploration/frontier_centroids.hpp"

#include <algorithm>
#include <cmath>

#include "qnav/exploration/cylinder_sampling.hpp"

namespace qnav::exploration {

FrontierCentroids::FrontierCentroids(const FrontierCentroidOptions& o)
    : options_(o),
      tracker_(o.path.min_z - o.frontier_margin, o.path.max_z + o.frontier_margin, o.clustering),
      field_(o.path),
      gain_(o.frustum, o.ray_step) {}

void FrontierCentroids::reset() {
  tracker_.reset();
  field_.reset();
  observations_.reset();
  spins_ = 0;
}

std::vector<ActionNode> FrontierCentroids::generate(const OccupancyMap& map, const Pose& pose) {
  const double res = map.resolution();
  if (offsets_.empty()) {
    const int r = static_cast<int>(std::ceil(options_.search_radius / res));
    for (int z = -r; z <= r; ++z)
      for (int y = -r; y <= r; ++y)
        for (int x = -r; x <= r; ++x) {
          const Eigen::Vector3d d = Eigen::Vector3d(x, y, z) * res;
          if (d.norm() <= options_.search_radius + 1e-9) offsets_.push_back(d);
        }
    std::stable_sort(offsets_.begin(), offsets_.end(),
                     [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a.norm() < b.norm(); });
  }
  const Eigen::Vector3d here = pose.position;
  observations_.add(here);
  field_.sync(map, here);
  tracker_.update(map);
  std::vector<ActionNode> nodes;
  for (const auto& [id, cluster] : tracker_.clusters()) {
    Eigen::Vector3d c = cluster.centroid;
    c.z() = std::clamp(c.z(), options_.path.min_z, options_.path.max_z);
    for (const auto& d : offsets_) {
      const Eigen::Vector3d p = field_.snap(c + d);
      if (p.z() < options_.path.min_z || p.z() > options_.path.max_z) continue;
      if (field_.cell_class_at(map, p) != CellClass::clear) continue;
      if ((p - here).norm() < options_.min_distance) break;
      ActionNode n;
      n.viewpoint.position = p;
      n.viewpoint.yaw = std::atan2(p.y() - here.y(), p.x() - here.x());
      n.cluster = static_cast<int>(id);
      nodes.push_back(n);
      break;
    }
  }
  std::vector<Eigen::Vector3d> targets;
  for (const auto& n : nodes) targets.push_back(n.viewpoint.position);
  field_.update(map, here, targets);
  std::vector<ActionNode> kept;
  for (auto& n : nodes) {
    n.path_length = field_.distance(n.viewpoint.position);
    if (!std::isfinite(n.path_length)) continue;
    n.information = gain_.evaluate(map, n.viewpoint.position, {n.viewpoint.yaw}).front();
    n.viewpoint.score =
        options_.weights.exploration(n.information, yaw_change(pose.yaw(), n.viewpoint.yaw), n.path_length);
    kept.push_back(n);
  }
  // Nothing reachable yet (a narrow first view): turn in place to see more.
  if (kept.empty() && spins_ < options_.spins) {
    ++spins_;
    ActionNode n;
    n.viewpoint.position = here;
    n.viewpoint.yaw = pose.yaw() + M_PI / 2;
    n.path_length = 0.0;
    n.viewpoint.score = -1e6;
    kept.push_back(n);
  } else if (!kept.empty()) {
    spins_ = 0;
  }
  if (options_.connect_observation_nodes) observations_.connect(kept, map, field_);
  return kept;
}

}  // namespace qnav::exploration

#include "qnav/exploration/frontier_viewpoints.hpp"

#include "qnav/mapping/voxel_traversal.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace qnav::exploration {

FrontierViewpoints::FrontierViewpoints(const FrontierViewpointOptions& o)
    : options_(o),
      tracker_(o.path.min_z - o.frontier_margin, o.path.max_z + o.frontier_margin, o.clustering),
      field_(o.path),
      gain_(o.frustum, o.ray_step) {}

void FrontierViewpoints::reset() {
  tracker_.reset();
  field_.reset();
  observations_.reset();
  candidates_.clear();
  looked_.clear();
  decisions_.clear();
}

bool FrontierViewpoints::given_up(const FrontierCluster& cluster) const {
  if (options_.max_views <= 0) return false;
  const double reach = options_.sampling.r_max + 0.5;
  int views = 0;
  for (const Pose& p : decisions_)
    if ((cluster.centroid - p.position).norm() <= reach && options_.frustum.contains(cluster.centroid - p.position, p.yaw()) &&
        ++views >= options_.max_views)
      return true;
  return false;
}

bool FrontierViewpoints::view_taken(const Eigen::Vector3d& position, double yaw) const {
  const double r = options_.looked_radius;
  if (!(r > 0) || looked_.empty()) return false;
  const Eigen::Vector3i c = voxel_key(position, r);
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const auto it = looked_.find(Eigen::Vector3i(c.x() + dx, c.y() + dy, c.z() + dz));
        if (it == looked_.end()) continue;
        for (const Pose& p : it->second)
          if ((p.position - position).norm() <= r && yaw_change(p.yaw(), yaw) <= options_.looked_yaw + 1e-9)
            return true;
      }
  return false;
}

size_t FrontierViewpoints::candidate_count() const {
  size_t n = 0;
  for (const auto& [id, c] : candidates_) n += c.size();
  return n;
}

double FrontierViewpoints::scaled_gain(const OccupancyMap& map, int voxels, size_t frontier_cells) {
  switch (options_.gain_scale) {
    case GainScale::voxels:
      return voxels;
    case GainScale::frustum:
      if (unknown_world_gain_ == 0) unknown_world_gain_ = std::max(1, gain_.unknown_world_gain(map.resolution()));
      return static_cast<double>(voxels) / unknown_world_gain_;
    case GainScale::frontier_cells:
      return static_cast<double>(frontier_cells);
  }
  return voxels;
}

std::vector<ViewpointCandidate> FrontierViewpoints::make_candidates(const OccupancyMap& map,
                                                                     const FrontierCluster& cluster) {
  // Positions: cylinder samples in the band, snapped to the safe-A* lattice, where the body
  // fits in known-free space and some of the cluster's cells are in range and line of sight.
  struct Position {
    Eigen::Vector3d p;
    std::vector<char> visible;
    int count;
  };
  std::vector<Position> positions;
  for (const Eigen::Vector3d& sample : cylinder_samples(cluster.centroid, options_.sampling)) {
    if (sample.z() < options_.path.min_z || sample.z() > options_.path.max_z) continue;
    const Eigen::Vector3d p = field_.snap(sample);
    if (field_.cell_class_at(map, p) != CellClass::clear) continue;
    Position pos{p, std::vector<char>(cluster.samples.size(), 0), 0};
    for (size_t i = 0; i < cluster.samples.size(); ++i) {
      pos.visible[i] = (cluster.samples[i] - p).norm() <= options_.frustum.range &&
                       line_of_sight(map, p, cluster.samples[i], false);
      pos.count += pos.visible[i];
    }
    if (pos.count > 0) positions.push_back(std::move(pos));
  }
  // IG is the expensive part: only for the positions that see most of the cluster.
  std::stable_sort(positions.begin(), positions.end(),
                   [](const Position& a, const Position& b) { return a.count > b.count; });
  if (static_cast<int>(positions.size()) > options_.max_positions) positions.resize(options_.max_positions);
  std::vector<ViewpointCandidate> out;
  const std::vector<double> yaws = yaw_candidates(0.0, options_.yaw_step);
  for (const auto& pos : positions) {
    // The yaws whose frustum holds some of the cluster's visible cells; IG only for those.
    std::vector<double> seeing;
    std::vector<std::vector<int>> covers;
    for (double yaw : yaws) {
      std::vector<int> cov;
      for (size_t i = 0; i < cluster.samples.size(); ++i)
        if (pos.visible[i] && options_.frustum.contains(cluster.samples[i] - pos.p, yaw)) cov.push_back(static_cast<int>(i));
      if (cov.empty()) continue;
      seeing.push_back(yaw);
      covers.push_back(std::move(cov));
    }
    if (seeing.empty()) continue;
    const std::vector<int> gains = gain_.evaluate(map, pos.p, seeing);
    for (size_t y = 0; y < seeing.size(); ++y) {
      if (gains[y] < options_.min_gain) continue;
      ViewpointCandidate c;
      c.position = pos.p;
      c.yaw = seeing[y];
      c.gain = gains[y];
      c.evaluated_at = map.update_count();
      c.covers = std::move(covers[y]);
      out.push_back(std::move(c));
    }
  }
  return out;
}

std::vector<ActionNode> FrontierViewpoints::generate(const OccupancyMap& map, const Pose& pose) {
  const Eigen::Vector3d here = pose.position;
  const double yaw_now = pose.yaw();
  observations_.add(here);
  field_.sync(map, here);
  tracker_.update(map);
  if (options_.max_views > 0) decisions_.push_back(pose);
  // Forget candidates of dissolved clusters, make those of new ones; a given-up cluster has none
  // (so below, a cluster without an entry is one given up).
  for (auto it = candidates_.begin(); it != candidates_.end();)
    it = tracker_.clusters().count(it->first) ? std::next(it) : candidates_.erase(it);
  for (const auto& [id, cluster] : tracker_.clusters()) {
    if (given_up(cluster)) candidates_.erase(id);
    else if (!candidates_.count(id)) candidates_[id] = make_candidates(map, cluster);
  }

  // D for every candidate from one Dijkstra field grown from the current pose.
  std::vector<Eigen::Vector3d> targets;
  for (const auto& [id, cs] : candidates_)
    for (const auto& c : cs) targets.push_back(c.position);
  field_.update(map, here, targets);

  std::vector<ActionNode> nodes;
  struct Scored {
    ViewpointCandidate* c;
    double d, s;
  };
  std::vector<ViewpointCandidate*> sources;  // the candidate behind each exploration node
  for (auto& [id, cs] : candidates_) {
    const FrontierCluster& cluster = tracker_.clusters().at(id);
    std::vector<Scored> scored;
    for (auto& c : cs) {
      const double d = field_.distance(c.position);
      if (!std::isfinite(d) || view_taken(c.position, c.yaw)) continue;
      scored.push_back({&c, d, options_.weights.exploration(scaled_gain(map, c.gain, c.covers.size()), yaw_change(yaw_now, c.yaw), d)});
    }
    std::stable_sort(scored.begin(), scored.end(), [](const Scored& a, const Scored& b) { return a.s > b.s; });
    // Greedy coverage of the cluster's cells by descending S.
    std::vector<char> covered(cluster.samples.size(), 0);
    size_t n_covered = 0, picked = 0;
    for (const auto& sc : scored) {
      size_t fresh = 0;
      for (int i : sc.c->covers) fresh += covered[i] == 0;
      if (fresh == 0) continue;
      for (int i : sc.c->covers)
        if (!covered[i]) {
          covered[i] = 1;
          ++n_covered;
        }
      ActionNode n;
      n.kind = ActionNode::Kind::exploration;
      n.viewpoint.position = sc.c->position;
      n.viewpoint.yaw = sc.c->yaw;
      n.viewpoint.score = sc.s;
      n.information = scaled_gain(map, sc.c->gain, sc.c->covers.size());
      n.path_length = sc.d;
      n.cluster = static_cast<int>(id);
      nodes.push_back(n);
      sources.push_back(sc.c);
      if (++picked >= static_cast<size_t>(options_.max_per_cluster) ||
          n_covered >= options_.coverage_fraction * static_cast<double>(cluster.samples.size()))
        break;
    }
  }
  // A cached IG goes stale as the map around the viewpoint fills in. The policy is about to
  // look at the best nodes: their IG is recomputed (and the cache updated) until the best
  // few are fresh, so a viewpoint whose unknown space was seen from elsewhere stops winning.
  const std::uint64_t now = map.update_count();
  for (int refreshed = 0; refreshed < options_.refresh_top;) {
    int best = -1;
    for (int i = 0; i < static_cast<int>(nodes.size()); ++i)
      if (sources[i] && (best < 0 || nodes[i].viewpoint.score > nodes[best].viewpoint.score)) best = i;
    if (best < 0) break;
    ViewpointCandidate* c = sources[best];
    if (c->evaluated_at == now) {
      sources[best] = nullptr;  // fresh: keep it, look at the next best
      ++refreshed;
      continue;
    }
    c->gain = gain_.evaluate(map, c->position, {c->yaw}).front();
    c->evaluated_at = now;
    nodes[best].information = scaled_gain(map, c->gain, c->covers.size());
    nodes[best].viewpoint.score =
        options_.weights.exploration(nodes[best].information, yaw_change(yaw_now, c->yaw), nodes[best].path_length);
    if (c->gain < options_.min_gain) {
      nodes.erase(nodes.begin() + best);
      sources.erase(sources.begin() + best);
    }
  }
  if (options_.turn_in_place) {
    // The current position is a viewpoint too: the best yaw that is not the current one.
    std::vector<double> yaws = yaw_candidates(yaw_now + options_.yaw_step, options_.yaw_step);
    yaws.pop_back();  // that one is the current yaw again
    const std::vector<int> gains = gain_.evaluate(map, here, yaws);
    // On the frontier-cell scale: the cells of every cluster this yaw would see.
    std::vector<size_t> cells(yaws.size(), 0);
    if (options_.gain_scale == GainScale::frontier_cells)
      for (const auto& [id, cluster] : tracker_.clusters()) {
        if (!candidates_.count(id)) continue;  // given up
        for (const Eigen::Vector3d& q : cluster.samples) {
          if ((q - here).norm() > options_.frustum.range) continue;
          bool checked = false, seen = false;
          for (size_t y = 0; y < yaws.size(); ++y) {
            if (!options_.frustum.contains(q - here, yaws[y])) continue;
            if (!checked) seen = line_of_sight(map, here, q, false), checked = true;
            cells[y] += seen;
          }
        }
      }
    int best = -1;
    std::vector<double> ig(yaws.size());
    for (size_t i = 0; i < yaws.size(); ++i) ig[i] = scaled_gain(map, gains[i], cells[i]);
    for (int i = 0; i < static_cast<int>(yaws.size()); ++i)
      if (gains[i] >= options_.min_gain && !view_taken(here, yaws[i]) &&
          (best < 0 || options_.weights.exploration(ig[i], yaw_change(yaw_now, yaws[i]), 0) >
                           options_.weights.exploration(ig[best], yaw_change(yaw_now, yaws[best]), 0)))
        best = i;
    if (best >= 0) {
      ActionNode n;
      n.viewpoint.position = here;
      n.viewpoint.yaw = yaws[best];
      n.information = ig[best];
      n.path_length = 0.0;
      n.viewpoint.score = options_.weights.exploration(ig[best], yaw_change(yaw_now, yaws[best]), 0.0);
      nodes.push_back(n);
    }
  }
  if (options_.looked_radius > 0) looked_[voxel_key(here, options_.looked_radius)].push_back(pose);
  if (options_.connect_observation_nodes) observations_.connect(nodes, map, field_);
  return nodes;
}

}  // namespace qnav::exploration

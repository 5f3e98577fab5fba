#include "qnav/exploration/exploration_tour.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "qnav/exploration/cylinder_sampling.hpp"

namespace qnav::exploration {

double leg_time(double path_length, double yaw_from, double yaw_to, const TourCostOptions& o) {
  const double translation = std::isfinite(path_length) ? path_length / o.v_max : kUnreachableLeg;
  return std::max(translation, yaw_change(yaw_from, yaw_to) / o.yaw_rate_max);
}

double first_leg_time(double path_length, const Eigen::Vector3d& here, double yaw_now, const Eigen::Vector3d& velocity,
                      const Viewpoint& to, const TourCostOptions& o) {
  double translation = std::isfinite(path_length) ? path_length / o.v_max : kUnreachableLeg;
  const Eigen::Vector3d leg = to.position - here;
  if (velocity.norm() > o.min_speed && leg.norm() > 1e-6) {
    const double c = std::clamp(velocity.normalized().dot(leg.normalized()), -1.0, 1.0);
    translation += o.w_dir * std::acos(c);
  }
  return std::max(translation, yaw_change(yaw_now, to.yaw) / o.yaw_rate_max);
}

LayeredPath cheapest_layered_path(const std::vector<int>& sizes, const std::function<double(int j)>& start_cost,
                                  const std::function<double(int layer, int from, int to)>& edge_cost) {
  LayeredPath out;
  if (sizes.empty() || std::any_of(sizes.begin(), sizes.end(), [](int s) { return s <= 0; })) return out;
  // Forward dynamic programming over the layers (the graph is a DAG, so this is Dijkstra's result).
  std::vector<std::vector<double>> best(sizes.size());
  std::vector<std::vector<int>> parent(sizes.size());
  best[0].resize(sizes[0]);
  parent[0].assign(sizes[0], -1);
  for (int j = 0; j < sizes[0]; ++j) best[0][j] = start_cost(j);
  for (size_t k = 1; k < sizes.size(); ++k) {
    best[k].assign(sizes[k], std::numeric_limits<double>::infinity());
    parent[k].assign(sizes[k], -1);
    for (int j = 0; j < sizes[k]; ++j)
      for (int i = 0; i < sizes[k - 1]; ++i) {
        const double v = best[k - 1][i] + edge_cost(static_cast<int>(k - 1), i, j);
        if (v < best[k][j] - 1e-12) {
          best[k][j] = v;
          parent[k][j] = i;
        }
      }
  }
  const auto& last = best.back();
  int j = static_cast<int>(std::min_element(last.begin(), last.end()) - last.begin());
  out.cost = last[j];
  out.chosen.assign(sizes.size(), -1);
  for (int k = static_cast<int>(sizes.size()) - 1; k >= 0; --k) {
    out.chosen[k] = j;
    j = parent[k][j];
  }
  return out;
}

namespace {
// The tour reads its fields at the viewpoints only, and measures through unknown space (free,
// as FUEL's tour does): an even field would flood the unknown space around the apartment.
SafePathOptions directed(SafePathOptions o) {
  o.goal_directed = true;
  return o;
}
}  // namespace

ExplorationTour::ExplorationTour(const ExplorationTourOptions& options)
    : options_(options), field_(directed(options.path)) {}

void ExplorationTour::reset() {
  field_.reset();
  cache_.clear();
  decision_ = 0;
  last_cluster_ = -1;
  have_last_ = false;
  exhausted_.clear();
}

std::uint64_t ExplorationTour::cell_key(const Eigen::Vector3d& p) const {
  const Eigen::Vector3i c = (p / options_.path.cell).array().floor().cast<int>();
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.x()) & 0x1FFFFF) << 42) |
         (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.y()) & 0x1FFFFF) << 21) |
         (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.z()) & 0x1FFFFF));
}

bool ExplorationTour::straight_clear(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double len = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(len / (0.5 * options_.path.cell))));
  for (int k = 0; k <= n; ++k)
    if (!field_.passable(map, a + (b - a) * (static_cast<double>(k) / n))) return false;
  return true;
}

std::pair<std::uint64_t, std::uint64_t> ExplorationTour::pair_key(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  // Symmetric on the lattice: one entry serves both directions.
  std::uint64_t ka = cell_key(a), kb = cell_key(b);
  if (ka > kb) std::swap(ka, kb);
  return {ka, kb};
}

void ExplorationTour::prefetch_lengths(const OccupancyMap& map, const std::vector<Eigen::Vector3d>& points) {
  // Pairs not cached yet: a straight segment where it is clear, else one Dijkstra field from
  // the point with most missing partners serves all of them (a cluster new since the last
  // decision costs one field, not one A* per other cluster).
  const size_t n = points.size();
  std::vector<std::vector<int>> missing(n);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      if (cell_key(points[i]) == cell_key(points[j])) continue;
      const auto key = pair_key(points[i], points[j]);
      auto it = cache_.find(key);
      if (it != cache_.end()) {
        it->second.used = decision_;
        continue;
      }
      if (straight_clear(map, points[i], points[j])) {
        cache_[key] = {(points[j] - points[i]).norm(), decision_};
        continue;
      }
      missing[i].push_back(static_cast<int>(j));
      missing[j].push_back(static_cast<int>(i));
    }
  for (;;) {
    size_t src = 0;
    for (size_t i = 1; i < n; ++i)
      if (missing[i].size() > missing[src].size()) src = i;
    if (n == 0 || missing[src].empty()) break;
    std::vector<Eigen::Vector3d> targets;
    for (int j : missing[src]) targets.push_back(points[j]);
    field_.update(map, points[src], targets);
    for (int j : missing[src]) {
      cache_[pair_key(points[src], points[j])] = {field_.distance(points[j]), decision_};
      auto& back = missing[j];
      back.erase(std::remove(back.begin(), back.end(), static_cast<int>(src)), back.end());
    }
    missing[src].clear();
  }
}

double ExplorationTour::length(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  if (cell_key(a) == cell_key(b)) return (b - a).norm();
  const auto key = pair_key(a, b);
  auto it = cache_.find(key);
  if (it != cache_.end()) {
    it->second.used = decision_;
    return it->second.length;
  }
  const double l = straight_clear(map, a, b) ? (b - a).norm() : field_.astar_length(map, a, b, options_.max_expansions);
  cache_[key] = {l, decision_};
  return l;
}

TourPlan ExplorationTour::plan(const OccupancyMap& map, const Pose& pose, const Eigen::Vector3d& velocity,
                               const std::vector<ActionNode>& nodes) {
  ++decision_;
  const Eigen::Vector3d here = pose.position;
  const double yaw_now = pose.yaw();
  field_.sync(map, here);
  TourPlan plan;

  // Group the exploration nodes by cluster (ordered by id: deterministic).
  // With tour_turn_in_place, an exploration node outside any cluster (the turn in place) is a
  // stop of its own, keyed below every cluster id: its first leg is the turn alone, so the
  // tour takes it first when looking around is worth more than flying on.
  std::map<int, std::vector<int>> members;
  for (int i = 0; i < static_cast<int>(nodes.size()); ++i) {
    if (nodes[i].kind != ActionNode::Kind::exploration) continue;
    if (nodes[i].cluster >= 0) members[nodes[i].cluster].push_back(i);
    else if (options_.tour_turn_in_place) members[kLooseNode - i].push_back(i);
  }
  // The viewpoint chosen last was reached and its cluster did not change: not again.
  if (last_cluster_ >= 0 && members.count(last_cluster_) &&
      (here - last_viewpoint_.position).norm() <= options_.reached_distance &&
      yaw_change(yaw_now, last_viewpoint_.yaw) <= options_.reached_yaw &&
      std::find(exhausted_.begin(), exhausted_.end(), last_cluster_) == exhausted_.end())
    exhausted_.push_back(last_cluster_);
  exhausted_.erase(std::remove_if(exhausted_.begin(), exhausted_.end(), [&](int c) { return !members.count(c); }),
                   exhausted_.end());
  for (int c : exhausted_) members.erase(c);
  plan.exhausted = static_cast<int>(exhausted_.size());
  last_cluster_ = -1;
  if (members.empty()) {
    have_last_ = false;
    return plan;
  }

  // Per cluster: the viewpoints worth flying to (FUEL's min_candidate_dist rule) and the one
  // standing for the cluster in the global tour (the one that sees most).
  struct Cluster {
    std::vector<int> candidates;
    int representative;
  };
  std::vector<Cluster> clusters;
  for (const auto& [id, idx] : members) {
    Cluster c;
    for (int i : idx)
      if ((nodes[i].viewpoint.position - here).norm() >= options_.min_candidate_distance) c.candidates.push_back(i);
    if (c.candidates.empty()) c.candidates = idx;
    c.representative = c.candidates.front();
    for (int i : c.candidates)
      if (nodes[i].information > nodes[c.representative].information) c.representative = i;
    clusters.push_back(std::move(c));
  }
  if (options_.min_gain_ratio > 0) {
    double top = 0.0;
    for (const Cluster& c : clusters) top = std::max(top, nodes[c.representative].information);
    clusters.erase(std::remove_if(clusters.begin(), clusters.end(),
                                  [&](const Cluster& c) {
                                    return nodes[c.representative].information < options_.min_gain_ratio * top;
                                  }),
                   clusters.end());
  }
  auto first_leg = [&](int i) {
    const ActionNode& n = nodes[i];
    const double d = n.path_length >= 0 && std::isfinite(n.path_length) ? n.path_length
                                                                         : length(map, here, n.viewpoint.position);
    return first_leg_time(d, here, yaw_now, velocity, n.viewpoint, options_.cost);
  };
  auto leg = [&](int i, int j) {
    const Viewpoint &a = nodes[i].viewpoint, &b = nodes[j].viewpoint;
    return leg_time(length(map, a.position, b.position), a.yaw, b.yaw, options_.cost);
  };

  // Global tour: the drone (0) and one viewpoint per cluster (1 ... n).
  const int n = static_cast<int>(clusters.size());
  {
    std::vector<Eigen::Vector3d> reps;
    for (const Cluster& c : clusters) reps.push_back(nodes[c.representative].viewpoint.position);
    prefetch_lengths(map, reps);
  }
  Eigen::MatrixXd cost = Eigen::MatrixXd::Zero(n + 1, n + 1);
  for (int j = 0; j < n; ++j) cost(0, j + 1) = first_leg(clusters[j].representative);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (i != j) cost(i + 1, j + 1) = leg(clusters[i].representative, clusters[j].representative);
  AtspTour tour;
  if (options_.objective == TourObjective::latency) {
    Eigen::VectorXd weight = Eigen::VectorXd::Zero(n + 1);
    for (int j = 0; j < n; ++j) weight[j + 1] = std::max(0.0, nodes[clusters[j].representative].information);
    tour = solve_open_latency_tour(cost, weight, options_.atsp);
  } else {
    tour = solve_open_atsp(cost, options_.atsp);
  }
  plan.clusters = n;

  // Local refinement over the first clusters of the tour (near ones only, the first always),
  // ending at the next cluster's tour viewpoint.
  std::vector<int> refined;  // cluster indices, tour order
  for (size_t k = 1; k < tour.order.size() && static_cast<int>(refined.size()) < options_.refine_clusters; ++k) {
    const Cluster& c = clusters[tour.order[k] - 1];
    if (!refined.empty() && (nodes[c.representative].viewpoint.position - here).norm() > options_.refine_radius) break;
    refined.push_back(tour.order[k] - 1);
  }
  std::vector<std::vector<int>> layers;
  for (int c : refined) layers.push_back(clusters[c].candidates);
  const size_t next = refined.size() + 1;
  if (next < tour.order.size()) layers.push_back({clusters[tour.order[next] - 1].representative});
  std::vector<int> sizes;
  std::vector<Eigen::Vector3d> layer_points;
  for (const auto& l : layers) {
    sizes.push_back(static_cast<int>(l.size()));
    for (int i : l) layer_points.push_back(nodes[i].viewpoint.position);
  }
  prefetch_lengths(map, layer_points);
  const LayeredPath local = cheapest_layered_path(
      sizes, [&](int j) { return first_leg(layers[0][j]); },
      [&](int k, int i, int j) { return leg(layers[k][i], layers[k + 1][j]); });

  for (size_t k = 0; k < refined.size(); ++k) plan.tour.push_back(layers[k][local.chosen[k]]);
  plan.cost = local.cost;
  for (size_t k = next; k < tour.order.size(); ++k) {
    const int node = clusters[tour.order[k] - 1].representative;
    if (k > next) plan.cost += leg(plan.tour.back(), node);
    plan.tour.push_back(node);
  }
  plan.chosen = plan.tour.front();
  // Commitment: the plan is re-solved at every decision, but a flight of a few metres changes
  // the frontier a little and the first leg of a near-tie flips between clusters far apart.
  // The viewpoint chosen last is kept while it is still offered and not yet reached.
  if (options_.commit && have_last_) {
    const bool reached = (here - last_viewpoint_.position).norm() <= options_.reached_distance &&
                         yaw_change(yaw_now, last_viewpoint_.yaw) <= options_.reached_yaw;
    int kept = -1;
    for (const auto& [id, idx] : members)
      for (int i : idx)
        if ((nodes[i].viewpoint.position - last_viewpoint_.position).norm() <= 0.5 * options_.path.cell &&
            yaw_change(nodes[i].viewpoint.yaw, last_viewpoint_.yaw) <= 1e-6)
          kept = i;
    if (!reached && kept >= 0 && kept != plan.chosen) {
      plan.tour.erase(std::remove_if(plan.tour.begin(), plan.tour.end(),
                                     [&](int i) { return nodes[i].cluster == nodes[kept].cluster; }),
                      plan.tour.end());
      plan.tour.insert(plan.tour.begin(), kept);
      plan.chosen = kept;
      plan.committed = true;
    }
  }
  have_last_ = true;
  last_cluster_ = nodes[plan.chosen].cluster;
  last_viewpoint_ = nodes[plan.chosen].viewpoint;

  // Lengths whose viewpoints are no longer on offer are forgotten.
  for (auto it = cache_.begin(); it != cache_.end();) it = it->second.used == decision_ ? std::next(it) : cache_.erase(it);
  return plan;
}

}  // namespace qnav::exploration

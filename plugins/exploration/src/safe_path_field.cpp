#include "qnav/exploration/safe_path_field.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <queue>
#include <unordered_map>

#include "qnav/planning/map_safety.hpp"

namespace qnav::exploration {

namespace {

struct Step {
  Eigen::Vector3i d;
  float length;  // in cells
};
const std::vector<Step>& steps26() {
  static const std::vector<Step> s = [] {
    std::vector<Step> out;
    for (int z = -1; z <= 1; ++z)
      for (int y = -1; y <= 1; ++y)
        for (int x = -1; x <= 1; ++x)
          if (x || y || z) out.push_back({{x, y, z}, std::sqrt(static_cast<float>(x * x + y * y + z * z))});
    return out;
  }();
  return s;
}

}  // namespace

using Item = SafePathField::HeapItem;

SafePathField::SafePathField(const SafePathOptions& options) : options_(options) {}

void SafePathField::reset() {
  class_.clear();
  dist_.clear();
  run_of_.clear();
  done_of_.clear();
  target_of_.clear();
  parent_.clear();
  run_ = 0;
  map_updates_seen_ = 0;
  settled_ = 0;
}

void SafePathField::allocate(const OccupancyMap& map, const Eigen::Vector3d& centre) {
  // Cells are aligned with the map's voxels (a cell centre is a voxel centre).
  const double res = map.resolution();
  const int stride = std::max(1, static_cast<int>(std::lround(options_.cell / res)));
  options_.cell = stride * res;
  const double c = options_.cell;
  const Eigen::Vector3d lo(centre.x() - 0.5 * options_.extent.x(), centre.y() - 0.5 * options_.extent.y(),
                           options_.min_z);
  // Cell centres on voxel centres: the lattice starts half a cell minus half a voxel before a
  // voxel boundary.
  origin_ = (lo.array() / res).floor().matrix() * res - Eigen::Vector3d::Constant(0.5 * (c - res));
  dims_ = Eigen::Vector3i(static_cast<int>(std::ceil(options_.extent.x() / c)),
                          static_cast<int>(std::ceil(options_.extent.y() / c)),
                          static_cast<int>(std::floor((options_.max_z - origin_.z()) / c)) + 1)
              .cwiseMax(1);
  const size_t n = static_cast<size_t>(dims_.x()) * dims_.y() * dims_.z();
  class_.assign(n, CellClass::untested);
  dist_.assign(n, std::numeric_limits<float>::infinity());
  run_of_.assign(n, 0u);
  done_of_.assign(n, 0u);
  target_of_.assign(n, 0u);
  parent_.assign(n, -1);
  run_ = 0;
}

Eigen::Vector3i SafePathField::cell_of(const Eigen::Vector3d& p) const {
  return ((p - origin_) / options_.cell).array().floor().cast<int>();
}
Eigen::Vector3d SafePathField::center(const Eigen::Vector3i& c) const {
  return origin_ + (c.cast<double>().array() + 0.5).matrix() * options_.cell;
}

CellClass SafePathField::classify(const OccupancyMap& map, const Eigen::Vector3d& p) const {
  if (p.z() < options_.min_z || p.z() > options_.max_z) return CellClass::blocked;
  // A body wholly outside everything observed touches unknown space only: no voxel to read
  // (the tour's fields, which cross unknown space, classify many such cells).
  const Eigen::Vector3d reach = Eigen::Vector3d::Constant(options_.radius + map.resolution());
  if (!map.known_bounds().intersects(Eigen::AlignedBox3d(p - reach, p + reach))) return CellClass::unknown;
  switch (body_class(map, p, options_.radius)) {
    case BodyClass::blocked: return CellClass::blocked;
    case BodyClass::touches_unknown: return CellClass::unknown;
    case BodyClass::clear: break;
  }
  return CellClass::clear;
}

CellClass SafePathField::cell_class(const OccupancyMap& map, const Eigen::Vector3i& c) {
  CellClass& k = class_[index(c)];
  if (k == CellClass::untested) k = classify(map, center(c));
  return k;
}

float SafePathField::cost_factor(const OccupancyMap& map, const Eigen::Vector3i& c) {
  const CellClass k = cell_class(map, c);
  if (k == CellClass::clear) return 1.0f;
  if (k == CellClass::blocked) return std::numeric_limits<float>::infinity();
  if ((center(c) - start_).norm() <= options_.free_start_radius) return 1.0f;
  return options_.unknown_blocked ? std::numeric_limits<float>::infinity() : static_cast<float>(options_.unknown_cost);
}

bool SafePathField::passable(const OccupancyMap& map, const Eigen::Vector3d& p) {
  sync(map, p);
  const Eigen::Vector3i c = cell_of(p);
  if (!inside(c)) return false;
  return std::isfinite(cost_factor(map, c));
}

void SafePathField::invalidate(const Eigen::AlignedBox3d& box) {
  if (box.isEmpty()) return;
  const Eigen::Vector3i lo = cell_of(box.min().array() - options_.radius - options_.cell).cwiseMax(0);
  const Eigen::Vector3i hi = cell_of(box.max().array() + options_.radius + options_.cell).cwiseMin(dims_ - Eigen::Vector3i::Ones());
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y) {
      const size_t row = index(Eigen::Vector3i(lo.x(), y, z));
      if (hi.x() >= lo.x()) std::fill(class_.begin() + row, class_.begin() + row + (hi.x() - lo.x() + 1), CellClass::untested);
    }
}

void SafePathField::sync(const OccupancyMap& map, const Eigen::Vector3d& centre) {
  if (!allocated()) allocate(map, centre);
  if (map.update_count() == map_updates_seen_) return;
  invalidate(map.changed_region(map_updates_seen_));
  map_updates_seen_ = map.update_count();
}

CellClass SafePathField::cell_class_at(const OccupancyMap& map, const Eigen::Vector3d& p) {
  if (!allocated()) allocate(map, p);
  const Eigen::Vector3i c = cell_of(p);
  return inside(c) ? cell_class(map, c) : CellClass::blocked;
}

void SafePathField::update(const OccupancyMap& map, const Eigen::Vector3d& start, const std::vector<Eigen::Vector3d>& targets) {
  sync(map, start);
  start_ = start;
  settled_ = 0;
  if (++run_ == 0) {
    std::fill(run_of_.begin(), run_of_.end(), 0u);
    std::fill(done_of_.begin(), done_of_.end(), 0u);
    std::fill(target_of_.begin(), target_of_.end(), 0u);
    run_ = 1;
  }
  const Eigen::Vector3i s = cell_of(start).cwiseMax(0).cwiseMin(dims_ - Eigen::Vector3i::Ones());
  // A drone just outside the lattice (below min_z after a low inspection, tracking error) grows
  // the field from the nearest cell: otherwise every node is unreachable and the episode ends
  // with no action nodes while the drone could climb back into the band.
  if (!inside(cell_of(start)) && (center(s) - start).norm() > options_.free_start_radius + options_.cell) return;
  // Targets still to settle (cells not passable can never settle; they are not waited for).
  size_t pending = 0;
  for (const auto& t : targets) {
    const Eigen::Vector3i c = cell_of(t);
    if (!inside(c) || !std::isfinite(cost_factor(map, c))) continue;
    if (target_of_[index(c)] != run_) target_of_[index(c)] = run_, ++pending;
  }
  const bool all = targets.empty();
  // The heuristic of goal_directed: the distance from a cell centre to the targets' box (0
  // inside it; 1-Lipschitz and never above a path length to a target: consistent). 0 for an
  // even field.
  const bool directed = options_.goal_directed && !all;
  Eigen::Vector3f box_lo = Eigen::Vector3f::Zero(), box_hi = Eigen::Vector3f::Zero();
  if (directed) {
    Eigen::AlignedBox3d box;
    for (const auto& t : targets) box.extend(center(cell_of(t)));
    box_lo = box.min().cast<float>();
    box_hi = box.max().cast<float>();
  }
  const size_t si = index(s);
  dist_[si] = 0.0f;
  run_of_[si] = run_;
  done_of_[si] = run_;
  parent_[si] = -1;
  if (!all && pending == 0) {  // no target can ever settle: nothing to grow
    settled_ = 1;
    return;
  }
  done_of_[si] = 0;
  // Neighbour index offsets and step lengths in steps26() order; a cell off the lattice's
  // border has all 26 neighbours inside, so only border cells need the bounds test.
  const std::vector<Step>& steps = steps26();
  const float cell = static_cast<float>(options_.cell);
  const Eigen::Vector3f origin_f = origin_.cast<float>();
  const auto heuristic = [&](int x, int y, int z) {
    if (!directed) return 0.0f;
    const Eigen::Vector3f p = origin_f + (Eigen::Vector3f(x, y, z).array() + 0.5f).matrix() * cell;
    return (p - p.cwiseMax(box_lo).cwiseMin(box_hi)).norm();
  };
  std::array<std::int64_t, 26> offset{};
  std::array<float, 26> step_length{};
  for (size_t k = 0; k < steps.size(); ++k) {
    offset[k] = (static_cast<std::int64_t>(steps[k].d.z()) * dims_.y() + steps[k].d.y()) * dims_.x() + steps[k].d.x();
    step_length[k] = steps[k].length * cell;
  }
  const float max_d = static_cast<float>(options_.max_distance);
  const float unknown_factor =
      options_.unknown_blocked ? std::numeric_limits<float>::infinity() : static_cast<float>(options_.unknown_cost);
  // The open set is a bucket queue (Dial's): bucket b holds the keys in [b·cell, (b+1)·cell).
  // A step costs at least one cell (its factor is at least 1), so a cell settled from bucket b
  // pushes into later buckets only: a bucket is complete when it is reached, and is sorted then
  // by (key, index). Cells are therefore settled in exactly the order of a binary heap on
  // (key, index): the fields, parents included, are the same as with std::priority_queue, at a
  // fraction of its cost (no log-depth sift per push and pop). A key that lands in the bucket
  // being read (rounding, a factor below 1, or goal_directed, whose steps towards the box add
  // less than their length to the key) is inserted in order behind the cursor: it is never
  // below the key just settled. Keys never exceed max_distance by more than one step, since the
  // search stops at the first settled key beyond it.
  const float max_factor = std::max({1.0f, static_cast<float>(options_.escape_cost),
                                     std::isfinite(unknown_factor) ? unknown_factor : 1.0f});
  const float inv_cell = 1.0f / cell;
  const size_t n_buckets = static_cast<size_t>((max_d + std::sqrt(3.0f) * cell * max_factor) * inv_cell) + 2;
  if (buckets_.size() < n_buckets) buckets_.resize(n_buckets);
  for (auto& b : buckets_) b.clear();
  const auto bucket_of = [&](float key) { return std::min(static_cast<size_t>(key * inv_cell), n_buckets - 1); };
  size_t current = 0, cursor = 0;  // the bucket being read and the next item in it
  const auto push = [&](Item it) {
    const size_t b = std::max(bucket_of(it.key), current);
    auto& v = buckets_[b];
    if (b == current) v.insert(std::upper_bound(v.begin() + static_cast<std::ptrdiff_t>(cursor), v.end(), it), it);
    else v.push_back(it);
  };
  const auto pop = [&](Item& out) {
    while (cursor >= buckets_[current].size()) {
      buckets_[current].clear();
      cursor = 0;
      if (++current >= n_buckets) return false;
      auto& v = buckets_[current];
      if (v.size() > 1) std::sort(v.begin(), v.end());
    }
    out = buckets_[current][cursor++];
    return true;
  };
  buckets_[bucket_of(heuristic(s.x(), s.y(), s.z()))].push_back({heuristic(s.x(), s.y(), s.z()), static_cast<std::uint32_t>(si)});
  const int dx = dims_.x(), dy = dims_.y(), dz = dims_.z();
  const int reach = static_cast<int>(std::ceil(options_.free_start_radius / options_.cell)) + 1;
  const auto near_start = [&](const Eigen::Vector3i& c) { return ((c - s).array().abs() <= reach).all(); };
  const bool escaping = options_.escape_radius > 0 && cell_class(map, s) == CellClass::blocked;
  const auto escape = [&](const Eigen::Vector3i& c) {
    const Eigen::Vector3d p = center(c);
    return (p - start).norm() <= options_.escape_radius && p.z() >= options_.min_z && p.z() <= options_.max_z &&
           map.state(p) == VoxelState::free;
  };
  Item top{};
  while (pop(top)) {
    // A cell's entries differ by their distance only (the heuristic is the cell's): the first
    // popped is its current distance, any later one is stale.
    if (done_of_[top.index] == run_) continue;
    const float g = dist_[top.index];
    done_of_[top.index] = run_;  // settled: distance() reports only these
    ++settled_;
    if (!all && target_of_[top.index] == run_) {
      target_of_[top.index] = 0;
      if (--pending == 0) break;
    }
    if (top.key > max_d) break;
    const int x = static_cast<int>(top.index % dx), y = static_cast<int>((top.index / dx) % dy),
              z = static_cast<int>(top.index / (static_cast<size_t>(dx) * dy));
    const bool interior = x > 0 && x < dx - 1 && y > 0 && y < dy - 1 && z > 0 && z < dz - 1;
    for (size_t k = 0; k < steps.size(); ++k) {
      if (!interior && !inside(Eigen::Vector3i(x, y, z) + steps[k].d)) continue;
      const size_t ni = static_cast<size_t>(static_cast<std::int64_t>(top.index) + offset[k]);
      const bool fresh = run_of_[ni] != run_;
      if (!fresh && dist_[ni] <= g) continue;
      CellClass known = class_[ni];
      if (known == CellClass::untested) known = cell_class(map, Eigen::Vector3i(x, y, z) + steps[k].d);
      float f = 1.0f;
      if (known == CellClass::blocked) {
        if (!escaping || !escape(Eigen::Vector3i(x, y, z) + steps[k].d)) continue;
        f = static_cast<float>(options_.escape_cost);
      } else if (known != CellClass::clear) {
        // cost_factor's rule for a cell touching unknown space; its distance test to the start
        // only where the cell can be within free_start_radius (a whole-cell bound per axis).
        const Eigen::Vector3i nc = Eigen::Vector3i(x, y, z) + steps[k].d;
        f = near_start(nc) ? cost_factor(map, nc) : unknown_factor;
        if (!std::isfinite(f)) continue;
      }
      const float nd = g + step_length[k] * f;
      if (!fresh && nd >= dist_[ni]) continue;
      dist_[ni] = nd;
      run_of_[ni] = run_;
      parent_[ni] = static_cast<std::int32_t>(top.index);
      push({directed ? nd + heuristic(x + steps[k].d.x(), y + steps[k].d.y(), z + steps[k].d.z()) : nd,
            static_cast<std::uint32_t>(ni)});
    }
  }
}

double SafePathField::distance(const Eigen::Vector3d& p) const {
  if (!allocated()) return std::numeric_limits<double>::infinity();
  const Eigen::Vector3i c = cell_of(p);
  if (!inside(c)) return std::numeric_limits<double>::infinity();
  const size_t i = index(c);
  return done_of_[i] == run_ ? static_cast<double>(dist_[i]) : std::numeric_limits<double>::infinity();
}

std::vector<Eigen::Vector3d> SafePathField::path_to(const Eigen::Vector3d& p) const {
  std::vector<Eigen::Vector3d> out;
  if (!std::isfinite(distance(p))) return out;
  for (std::int64_t i = static_cast<std::int64_t>(index(cell_of(p))); i >= 0; i = parent_[static_cast<size_t>(i)]) {
    const size_t u = static_cast<size_t>(i);
    out.push_back(center(Eigen::Vector3i(static_cast<int>(u % dims_.x()), static_cast<int>((u / dims_.x()) % dims_.y()),
                                         static_cast<int>(u / (static_cast<size_t>(dims_.x()) * dims_.y())))));
    if (out.size() > class_.size()) break;  // never loops; a guard against a corrupted parent chain
  }
  std::reverse(out.begin(), out.end());
  return out;
}

double SafePathField::astar_length(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   size_t max_expansions) {
  if (!allocated()) allocate(map, a);
  const Eigen::Vector3i s = cell_of(a), g = cell_of(b);
  if (!inside(s) || !inside(g) || !std::isfinite(cost_factor(map, g))) return std::numeric_limits<double>::infinity();
  const float cell = static_cast<float>(options_.cell);
  auto h = [&](const Eigen::Vector3i& c) { return static_cast<float>((c - g).cast<float>().norm()) * cell; };
  std::unordered_map<std::uint32_t, float> cost;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  const auto si = static_cast<std::uint32_t>(index(s)), gi = static_cast<std::uint32_t>(index(g));
  cost[si] = 0.0f;
  open.push({h(s), si});
  size_t expansions = 0;
  while (!open.empty() && expansions < max_expansions) {
    const Item top = open.top();
    open.pop();
    const Eigen::Vector3i c(static_cast<int>(top.index % dims_.x()),
                            static_cast<int>((top.index / dims_.x()) % dims_.y()),
                            static_cast<int>(top.index / (static_cast<size_t>(dims_.x()) * dims_.y())));
    const float gc = cost[top.index];
    if (top.key > gc + h(c) + 1e-4f) continue;  // stale entry
    if (top.index == gi) return gc;
    ++expansions;
    for (const auto& st : steps26()) {
      const Eigen::Vector3i n = c + st.d;
      if (!inside(n)) continue;
      const float f = cost_factor(map, n);
      if (!std::isfinite(f)) continue;
      const float nd = gc + st.length * cell * f;
      const auto ni = static_cast<std::uint32_t>(index(n));
      auto it = cost.find(ni);
      if (it != cost.end() && nd >= it->second) continue;
      cost[ni] = nd;
      open.push({nd + h(n), ni});
    }
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace qnav::exploration

#include "qnav/planning/grid_search.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <unordered_map>

namespace qnav {

namespace {

struct Step {
  Eigen::Vector3i d;
  float cost;  // in voxels
};

const std::vector<Step>& steps26() {
  static const std::vector<Step> steps = [] {
    std::vector<Step> s;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (dx || dy || dz) s.push_back({{dx, dy, dz}, std::sqrt(static_cast<float>(dx * dx + dy * dy + dz * dz))});
    return s;
  }();
  return steps;
}

struct QueueItem {
  float key;
  size_t index;
  bool operator>(const QueueItem& o) const { return key > o.key || (key == o.key && index > o.index); }
};

}  // namespace

std::vector<float> distance_field(const GridShape& grid, const std::vector<Eigen::Vector3i>& sources,
                                  const Passable& passable) {
  std::vector<float> dist(grid.size(), kUnreachable);
  std::priority_queue<QueueItem, std::vector<QueueItem>, std::greater<QueueItem>> open;
  for (const auto& s : sources) {
    if (!grid.contains(s) || !passable(s)) continue;
    dist[grid.index(s)] = 0.0f;
    open.push({0.0f, grid.index(s)});
  }
  const float res = static_cast<float>(grid.resolution);
  std::vector<signed char> pass(grid.size(), -1);  // cached passability
  auto ok = [&](const Eigen::Vector3i& c, size_t i) {
    if (pass[i] < 0) pass[i] = passable(c) ? 1 : 0;
    return pass[i] == 1;
  };
  while (!open.empty()) {
    const QueueItem top = open.top();
    open.pop();
    if (top.key > dist[top.index]) continue;
    const Eigen::Vector3i c = grid.cell(top.index);
    for (const auto& s : steps26()) {
      const Eigen::Vector3i n = c + s.d;
      if (!grid.contains(n)) continue;
      const size_t ni = grid.index(n);
      const float nd = top.key + s.cost * res;
      if (nd >= dist[ni] || !ok(n, ni)) continue;
      dist[ni] = nd;
      open.push({nd, ni});
    }
  }
  return dist;
}

std::vector<Eigen::Vector3i> descend(const GridShape& grid, const std::vector<float>& field, const Eigen::Vector3i& start) {
  std::vector<Eigen::Vector3i> path;
  if (!grid.contains(start) || !std::isfinite(field[grid.index(start)])) return path;
  Eigen::Vector3i c = start;
  path.push_back(c);
  const float res = static_cast<float>(grid.resolution);
  while (field[grid.index(c)] > 0.0f) {
    // The predecessor on a shortest path minimises field + step cost (plain steepest descent
    // would take diagonal steps that lower the field less than they cost).
    Eigen::Vector3i best = c;
    float best_total = std::numeric_limits<float>::infinity();
    const float here = field[grid.index(c)];
    for (const auto& s : steps26()) {
      const Eigen::Vector3i n = c + s.d;
      if (!grid.contains(n)) continue;
      const float d = field[grid.index(n)];
      if (!(d < here)) continue;
      const float total = d + s.cost * res;
      if (total < best_total) {
        best_total = total;
        best = n;
      }
    }
    if (best == c) break;  // cannot happen on a Dijkstra field; guards against a corrupt one
    c = best;
    path.push_back(c);
  }
  return path;
}

AStarResult astar(const GridShape& grid, const Eigen::Vector3i& start, const Eigen::Vector3i& goal,
                  const Passable& passable, size_t max_expansions, bool partial) {
  AStarResult result;
  // The start is where the body already is: it need not pass the test (a drone 0.25 m from a
  // wall must still be able to move away from it).
  if (!grid.contains(start) || !grid.contains(goal)) return result;
  if (!partial && !passable(goal)) return result;
  const float res = static_cast<float>(grid.resolution);
  auto h = [&](const Eigen::Vector3i& c) { return (c - goal).cast<float>().norm() * res; };
  std::unordered_map<size_t, float> g;
  std::unordered_map<size_t, size_t> parent;
  std::unordered_map<size_t, bool> pass_cache;
  std::priority_queue<QueueItem, std::vector<QueueItem>, std::greater<QueueItem>> open;
  const size_t si = grid.index(start), gi = grid.index(goal);
  g[si] = 0.0f;
  open.push({h(start), si});
  size_t closest = si;
  float closest_h = h(start);
  while (!open.empty() && result.expansions < max_expansions) {
    const QueueItem top = open.top();
    open.pop();
    const Eigen::Vector3i c = grid.cell(top.index);
    const float gc = g[top.index];
    if (top.key > gc + h(c) + 1e-5f) continue;  // stale entry
    ++result.expansions;
    if (top.index == gi) break;
    if (h(c) < closest_h) {
      closest_h = h(c);
      closest = top.index;
    }
    for (const auto& s : steps26()) {
      const Eigen::Vector3i n = c + s.d;
      if (!grid.contains(n)) continue;
      const size_t ni = grid.index(n);
      const float ng = gc + s.cost * res;
      auto it = g.find(ni);
      if (it != g.end() && ng >= it->second) continue;
      auto pc = pass_cache.find(ni);
      const bool ok = pc != pass_cache.end() ? pc->second : (pass_cache[ni] = passable(n));
      if (!ok) continue;
      g[ni] = ng;
      parent[ni] = top.index;
      open.push({ng + h(n), ni});
    }
  }
  size_t last = gi;
  if (!g.count(gi)) {
    if (!partial || closest == si) return result;
    last = closest;
  }
  result.reached = last == gi;
  for (size_t i = last;; i = parent[i]) {
    result.cells.push_back(grid.cell(i));
    if (i == si) break;
  }
  std::reverse(result.cells.begin(), result.cells.end());
  result.length = g[last];
  return result;
}

namespace {
// Every voxel the segment a-b passes through (3D DDA, Amanatides & Woo), so a shortcut can
// never clip the corner of a blocked voxel between two samples.
bool segment_passable(const GridShape& grid, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Passable& passable) {
  Eigen::Vector3i c = grid.cell_of(a);
  const Eigen::Vector3i end = grid.cell_of(b);
  const Eigen::Vector3d d = b - a;
  Eigen::Vector3i step;
  Eigen::Vector3d t_max, t_delta;
  for (int k = 0; k < 3; ++k) {
    step[k] = d[k] > 0 ? 1 : d[k] < 0 ? -1 : 0;
    const double boundary = grid.origin[k] + (c[k] + (step[k] > 0 ? 1 : 0)) * grid.resolution;
    t_max[k] = step[k] ? (boundary - a[k]) / d[k] : std::numeric_limits<double>::infinity();
    t_delta[k] = step[k] ? grid.resolution / std::abs(d[k]) : std::numeric_limits<double>::infinity();
  }
  for (int guard = 0; guard < 100000; ++guard) {
    if (!passable(c)) return false;
    if (c == end) return true;
    int k = 0;
    if (t_max[1] < t_max[k]) k = 1;
    if (t_max[2] < t_max[k]) k = 2;
    if (t_max[k] > 1.0) return true;  // numerically at b
    c[k] += step[k];
    t_max[k] += t_delta[k];
  }
  return false;
}
}  // namespace

std::vector<Eigen::Vector3d> shortcut_path(const GridShape& grid, const std::vector<Eigen::Vector3i>& cells,
                                           const Passable& passable) {
  std::vector<Eigen::Vector3d> out;
  if (cells.empty()) return out;
  size_t i = 0;
  out.push_back(grid.center(cells[0]));
  while (i + 1 < cells.size()) {
    size_t j = cells.size() - 1;
    while (j > i + 1 && !segment_passable(grid, grid.center(cells[i]), grid.center(cells[j]), passable)) --j;
    out.push_back(grid.center(cells[j]));
    i = j;
  }
  return out;
}

std::vector<Eigen::Vector3d> shortcut_path(const GridShape& grid, const std::vector<Eigen::Vector3i>& cells,
                                           const std::function<bool(const Eigen::Vector3d&)>& point_ok, double step) {
  std::vector<Eigen::Vector3d> out;
  if (cells.empty()) return out;
  auto clear = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const double len = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
    for (int k = 1; k < n; ++k)
      if (!point_ok(a + (b - a) * (static_cast<double>(k) / n))) return false;
    return true;
  };
  size_t i = 0;
  out.push_back(grid.center(cells[0]));
  while (i + 1 < cells.size()) {
    size_t j = cells.size() - 1;
    while (j > i + 1 && !clear(grid.center(cells[i]), grid.center(cells[j]))) --j;
    out.push_back(grid.center(cells[j]));
    i = j;
  }
  return out;
}

double polyline_length(const std::vector<Eigen::Vector3d>& points) {
  double len = 0.0;
  for (size_t i = 1; i < points.size(); ++i) len += (points[i] - points[i - 1]).norm();
  return len;
}

}  // namespace qnav

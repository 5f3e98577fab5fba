#include "floor_plan.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace qnav::sim {

namespace {

double uniform(std::mt19937_64& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

// The edge two rooms share (on a wall line), if it is long enough for a doorway.
bool shared_edge(const Eigen::AlignedBox2d& a, const Eigen::AlignedBox2d& b, WallLine& edge) {
  constexpr double eps = 1e-6;
  for (int axis = 0; axis < 2; ++axis) {
    const int other = 1 - axis;
    for (const auto& [lo, hi] : {std::pair{&a, &b}, std::pair{&b, &a}}) {
      if (std::abs(lo->max()[axis] - hi->min()[axis]) > eps) continue;
      const double from = std::max(a.min()[other], b.min()[other]);
      const double to = std::min(a.max()[other], b.max()[other]);
      if (to - from <= 0) continue;
      edge.along_x = axis == 1;  // rooms stacked along y share a wall that runs along x
      edge.coord = lo->max()[axis];
      edge.from = from;
      edge.to = to;
      return true;
    }
  }
  return false;
}

int find(std::vector<int>& parent, int i) { return parent[i] == i ? i : parent[i] = find(parent, parent[i]); }

}  // namespace

FloorPlan make_floor_plan(const ApartmentOptions& o, std::mt19937_64& rng) {
  FloorPlan plan;
  const double area = uniform(rng, o.min_area, o.max_area);
  const int wanted = std::clamp(static_cast<int>(std::lround(area / 18.0 + uniform(rng, -1.0, 1.0))), o.min_rooms,
                                o.max_rooms);
  const double aspect = uniform(rng, 1.0, 1.7);
  const double w = std::sqrt(area * aspect), d = area / w;
  plan.outline = Eigen::AlignedBox2d(Eigen::Vector2d(0, 0), Eigen::Vector2d(w, d));
  plan.ceiling = uniform(rng, o.min_ceiling, o.max_ceiling);
  plan.rooms.push_back(plan.outline);
  plan.walls.push_back({true, 0, 0, w});
  plan.walls.push_back({true, d, 0, w});
  plan.walls.push_back({false, 0, 0, d});
  plan.walls.push_back({false, w, 0, d});

  // Split the largest splittable room across its longer side until there are enough rooms.
  while (static_cast<int>(plan.rooms.size()) < wanted) {
    int best = -1;
    double best_area = 0;
    for (size_t i = 0; i < plan.rooms.size(); ++i) {
      const Eigen::Vector2d s = plan.rooms[i].sizes();
      if (std::max(s.x(), s.y()) >= 2 * o.min_room_side && s.prod() > best_area) {
        best = static_cast<int>(i);
        best_area = s.prod();
      }
    }
    if (best < 0) break;
    const Eigen::AlignedBox2d r = plan.rooms[best];
    const Eigen::Vector2d s = r.sizes();
    const int axis = s.x() >= s.y() ? 0 : 1;
    const double lo = r.min()[axis] + std::max(o.min_room_side, 0.35 * s[axis]);
    const double hi = r.max()[axis] - std::max(o.min_room_side, 0.35 * s[axis]);
    const double cut = lo < hi ? uniform(rng, lo, hi) : 0.5 * (r.min()[axis] + r.max()[axis]);
    Eigen::AlignedBox2d a = r, b = r;
    a.max()[axis] = cut;
    b.min()[axis] = cut;
    plan.rooms[best] = a;
    plan.rooms.push_back(b);
    const int other = 1 - axis;
    plan.walls.push_back({axis == 1, cut, r.min()[other], r.max()[other]});
  }

  // Doorways: a random spanning tree over rooms that share a long enough wall, plus a few
  // extra doors, so every room is reachable and some have two ways in.
  struct Candidate {
    int a, b;
    WallLine edge;
  };
  std::vector<Candidate> candidates;
  const double need = o.door_width_max + 2 * (0.3 + o.wall_thickness);
  for (size_t i = 0; i < plan.rooms.size(); ++i)
    for (size_t j = i + 1; j < plan.rooms.size(); ++j) {
      WallLine e;
      if (shared_edge(plan.rooms[i], plan.rooms[j], e) && e.to - e.from >= need)
        candidates.push_back({static_cast<int>(i), static_cast<int>(j), e});
    }
  std::shuffle(candidates.begin(), candidates.end(), rng);
  std::vector<int> parent(plan.rooms.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& c : candidates) {
    const bool joins = find(parent, c.a) != find(parent, c.b);
    if (!joins && uniform(rng, 0, 1) > 0.25) continue;
    parent[find(parent, c.a)] = find(parent, c.b);
    Doorway door;
    door.width = uniform(rng, o.door_width_min, o.door_width_max);
    door.height = o.door_height;
    const double margin = 0.5 * door.width + 0.3 + o.wall_thickness;
    const double along = uniform(rng, c.edge.from + margin, c.edge.to - margin);
    door.along_x = c.edge.along_x;
    door.center = c.edge.along_x ? Eigen::Vector2d(along, c.edge.coord) : Eigen::Vector2d(c.edge.coord, along);
    door.room_a = c.a;
    door.room_b = c.b;
    plan.doorways.push_back(door);
  }
  return plan;
}

}  // namespace qnav::sim

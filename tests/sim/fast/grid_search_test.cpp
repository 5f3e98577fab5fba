// Voxel grid search (planning/grid_search.hpp): A*, distance fields with descent, shortcut paths, unreachable goals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <set>

#include "qnav/planning/grid_search.hpp"

namespace qnav {
namespace {

GridShape grid(int x, int y, int z, double res = 0.1, const Eigen::Vector3d& origin = Eigen::Vector3d(-1, 2, 0.5)) {
  GridShape g;
  g.origin = origin;
  g.resolution = res;
  g.dims = Eigen::Vector3i(x, y, z);
  return g;
}

// The 26-connected shortest length between two cells on an empty grid: diagonal steps first.
double octile_3d(const Eigen::Vector3i& a, const Eigen::Vector3i& b, double res) {
  std::vector<int> d = {std::abs(a.x() - b.x()), std::abs(a.y() - b.y()), std::abs(a.z() - b.z())};
  std::sort(d.begin(), d.end());  // d[0] <= d[1] <= d[2]
  return res * (d[0] * std::sqrt(3.0) + (d[1] - d[0]) * std::sqrt(2.0) + (d[2] - d[1]));
}

double cell_path_length(const std::vector<Eigen::Vector3i>& cells, double res) {
  double len = 0;
  for (size_t i = 1; i < cells.size(); ++i) len += res * (cells[i] - cells[i - 1]).cast<double>().norm();
  return len;
}

void expect_connected(const std::vector<Eigen::Vector3i>& cells, const Passable& passable) {
  for (size_t i = 0; i < cells.size(); ++i) {
    EXPECT_TRUE(passable(cells[i])) << "cell " << cells[i].transpose() << " is blocked";
    if (i == 0) continue;
    const Eigen::Vector3i d = cells[i] - cells[i - 1];
    EXPECT_LE(d.cwiseAbs().maxCoeff(), 1) << "a jump between " << cells[i - 1].transpose() << " and " << cells[i].transpose();
    EXPECT_GT(d.cwiseAbs().maxCoeff(), 0) << "a repeated cell";
  }
}

// Random obstacles (fixed seed), with two cells kept free.
struct RandomWorld {
  GridShape g;
  std::vector<char> blocked;
  RandomWorld(const GridShape& shape, double density, unsigned seed, const std::vector<Eigen::Vector3i>& keep) : g(shape) {
    std::mt19937 rng(seed);
    std::bernoulli_distribution b(density);
    blocked.resize(g.size());
    for (auto& c : blocked) c = b(rng);
    for (const auto& k : keep) blocked[g.index(k)] = 0;
  }
  Passable passable() const {
    return [this](const Eigen::Vector3i& c) { return g.contains(c) && !blocked[g.index(c)]; };
  }
};

TEST(GridShape, IndexCellAndCentreAreConsistent) {
  const GridShape g = grid(7, 5, 3);
  EXPECT_EQ(g.size(), 105u);
  for (size_t i = 0; i < g.size(); ++i) {
    const Eigen::Vector3i c = g.cell(i);
    ASSERT_TRUE(g.contains(c));
    ASSERT_EQ(g.index(c), i);
    ASSERT_EQ(g.cell_of(g.center(c)), c);
  }
  EXPECT_FALSE(g.contains({7, 0, 0}));
  EXPECT_FALSE(g.contains({0, -1, 0}));
}

TEST(AStar, EmptyGridGivesTheStraight26ConnectedCost) {
  const GridShape g = grid(20, 20, 10);
  const Passable all = [&](const Eigen::Vector3i& c) { return g.contains(c); };
  const std::vector<std::pair<Eigen::Vector3i, Eigen::Vector3i>> cases = {
      {{1, 2, 3}, {15, 9, 5}}, {{0, 0, 0}, {19, 19, 9}}, {{5, 5, 5}, {5, 5, 5}}, {{3, 17, 1}, {12, 2, 8}}, {{0, 4, 2}, {19, 4, 2}}};
  for (const auto& [a, b] : cases) {
    const AStarResult r = astar(g, a, b, all);
    ASSERT_FALSE(r.cells.empty()) << a.transpose() << " -> " << b.transpose();
    EXPECT_EQ(r.cells.front(), a);
    EXPECT_EQ(r.cells.back(), b);
    EXPECT_NEAR(r.length, octile_3d(a, b, g.resolution), 1e-4) << a.transpose() << " -> " << b.transpose();
    EXPECT_NEAR(cell_path_length(r.cells, g.resolution), r.length, 1e-4);
    expect_connected(r.cells, all);
  }
}

TEST(AStar, WallWithOneHoleRoutesThroughTheHole) {
  const GridShape g = grid(20, 20, 1);
  const Eigen::Vector3i hole(10, 15, 0);
  const Passable p = [&](const Eigen::Vector3i& c) { return g.contains(c) && (c.x() != 10 || c == hole); };
  const Eigen::Vector3i a(2, 2, 0), b(18, 2, 0);
  const AStarResult r = astar(g, a, b, p);
  ASSERT_FALSE(r.cells.empty());
  EXPECT_NE(std::find(r.cells.begin(), r.cells.end(), hole), r.cells.end()) << "the path skipped the hole";
  expect_connected(r.cells, p);
  // Optimal: a -> hole -> b, each leg a 26-connected straight cost.
  EXPECT_NEAR(r.length, octile_3d(a, hole, g.resolution) + octile_3d(hole, b, g.resolution), 1e-4);
  // Moving the hole moves the path.
  const Eigen::Vector3i hole2(10, 4, 0);
  const Passable p2 = [&](const Eigen::Vector3i& c) { return g.contains(c) && (c.x() != 10 || c == hole2); };
  const AStarResult r2 = astar(g, a, b, p2);
  EXPECT_NE(std::find(r2.cells.begin(), r2.cells.end(), hole2), r2.cells.end());
  EXPECT_LT(r2.length, r.length);
}

TEST(AStar, UnreachableOrBlockedEndsGiveNoPath) {
  const GridShape g = grid(12, 12, 3);
  // The goal (6, 6, 1) is enclosed in a shell of blocked cells.
  const Eigen::Vector3i goal(6, 6, 1);
  const Passable shell = [&](const Eigen::Vector3i& c) {
    if (!g.contains(c)) return false;
    const Eigen::Vector3i d = (c - goal).cwiseAbs();
    return !(d.maxCoeff() == 1);
  };
  const AStarResult r = astar(g, {0, 0, 0}, goal, shell);
  EXPECT_TRUE(r.cells.empty());
  EXPECT_GT(r.expansions, 10u);  // it searched before giving up
  const std::vector<float> field = distance_field(g, {goal}, shell);
  EXPECT_EQ(field[g.index({0, 0, 0})], kUnreachable);
  EXPECT_EQ(field[g.index(goal)], 0.0f);
  EXPECT_TRUE(descend(g, field, {0, 0, 0}).empty());
  // Blocked start or goal.
  const Passable all = [&](const Eigen::Vector3i& c) { return g.contains(c); };
  const Passable not_goal = [&](const Eigen::Vector3i& c) { return g.contains(c) && c != goal; };
  EXPECT_TRUE(astar(g, {0, 0, 0}, goal, not_goal).cells.empty());
  // The start is where the body already is: a start cell that fails the test still leads out.
  const AStarResult out = astar(g, goal, {0, 0, 0}, not_goal);
  ASSERT_FALSE(out.cells.empty());
  EXPECT_TRUE(out.reached);
  EXPECT_EQ(out.cells.back(), Eigen::Vector3i(0, 0, 0));
  // Outside the grid.
  EXPECT_TRUE(astar(g, {0, 0, 0}, {12, 0, 0}, all).cells.empty());
  EXPECT_TRUE(descend(g, field, {-1, 0, 0}).empty());
}

TEST(AStar, PartialPathsEndAtTheReachableCellNearestTheGoal) {
  const GridShape g = grid(12, 12, 3);
  const Eigen::Vector3i goal(6, 6, 1);
  const Passable shell = [&](const Eigen::Vector3i& c) {
    return g.contains(c) && (c - goal).cwiseAbs().maxCoeff() != 1;
  };
  const AStarResult r = astar(g, {0, 0, 1}, goal, shell, 2000000, true);
  ASSERT_FALSE(r.cells.empty());
  EXPECT_FALSE(r.reached);
  // Nothing reachable is nearer the enclosed goal than two cells (the shell is one cell thick).
  EXPECT_NEAR((r.cells.back() - goal).cast<double>().norm(), 2.0, 1e-9);
  for (const auto& c : r.cells) EXPECT_TRUE(shell(c));
}

TEST(DistanceField, DescentLengthEqualsTheFieldAndMatchesAStar) {
  const GridShape g = grid(30, 25, 6, 0.1);
  const Eigen::Vector3i goal(27, 20, 4), start(1, 2, 1);
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    const RandomWorld w(g, 0.25, seed, {goal, start});
    const Passable p = w.passable();
    const std::vector<float> field = distance_field(g, {goal}, p);
    ASSERT_EQ(field.size(), g.size());
    const float at_start = field[g.index(start)];
    if (!std::isfinite(at_start)) continue;  // this seed walled the start off
    const std::vector<Eigen::Vector3i> cells = descend(g, field, start);
    ASSERT_FALSE(cells.empty());
    EXPECT_EQ(cells.front(), start);
    EXPECT_EQ(cells.back(), goal);
    expect_connected(cells, p);
    EXPECT_NEAR(cell_path_length(cells, g.resolution), at_start, 1e-4) << "seed " << seed;
    // The field is the true geodesic distance: A* finds the same length.
    const AStarResult r = astar(g, start, goal, p);
    ASSERT_FALSE(r.cells.empty());
    EXPECT_NEAR(r.length, at_start, 1e-4) << "seed " << seed;
    // Blocked cells are unreachable; the field obeys the triangle inequality between neighbours.
    for (size_t i = 0; i < g.size(); ++i) {
      const Eigen::Vector3i c = g.cell(i);
      if (!p(c)) {
        ASSERT_EQ(field[i], kUnreachable);
        continue;
      }
      if (!std::isfinite(field[i])) continue;
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const Eigen::Vector3i n = c + Eigen::Vector3i(dx, dy, dz);
            if (n == c || !g.contains(n) || !p(n)) continue;
            ASSERT_LE(field[g.index(n)], field[i] + g.resolution * std::sqrt(dx * dx + dy * dy + dz * dz) + 1e-5);
          }
    }
  }
}

TEST(DistanceField, SeveralSourcesTakeTheNearest) {
  const GridShape g = grid(40, 3, 1);
  const Passable all = [&](const Eigen::Vector3i& c) { return g.contains(c); };
  const std::vector<float> field = distance_field(g, {{0, 1, 0}, {39, 1, 0}}, all);
  for (int x = 0; x < 40; ++x) EXPECT_NEAR(field[g.index({x, 1, 0})], 0.1 * std::min(x, 39 - x), 1e-5) << x;
  // A blocked source is ignored.
  const Passable no_right = [&](const Eigen::Vector3i& c) { return g.contains(c) && c != Eigen::Vector3i(39, 1, 0); };
  const std::vector<float> one = distance_field(g, {{0, 1, 0}, {39, 1, 0}}, no_right);
  EXPECT_NEAR(one[g.index({38, 1, 0})], 3.8, 1e-5);
}

// Whether the segment a-b passes through the interior of a blocked cell (deeper than 1/1000 of a
// voxel: touching a cell's corner or edge, as every diagonal step between voxel centres does, is not crossing).
// Returns the first such cell, if any.
std::optional<Eigen::Vector3i> crosses_blocked(const GridShape& g, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                               const Passable& p) {
  const Eigen::Vector3i lo = g.cell_of(a.cwiseMin(b)), hi = g.cell_of(a.cwiseMax(b));
  const double shrink = 1e-3 * g.resolution;
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const Eigen::Vector3i c(x, y, z);
        if (p(c)) continue;
        // Slab test of the segment against the shrunken cell.
        const Eigen::Vector3d cmin = g.origin + c.cast<double>() * g.resolution + Eigen::Vector3d::Constant(shrink);
        const Eigen::Vector3d cmax = cmin + Eigen::Vector3d::Constant(g.resolution - 2 * shrink);
        double t0 = 0, t1 = 1;
        bool miss = false;
        for (int k = 0; k < 3 && !miss; ++k) {
          const double d = b[k] - a[k];
          if (std::abs(d) < 1e-15) {
            miss = a[k] < cmin[k] || a[k] > cmax[k];
            continue;
          }
          double ta = (cmin[k] - a[k]) / d, tb = (cmax[k] - a[k]) / d;
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
          miss = t0 > t1;
        }
        if (!miss) return c;
      }
  return std::nullopt;
}

TEST(ShortcutPath, StaysInFreeSpaceAndIsNoLonger) {
  const GridShape g = grid(30, 30, 4, 0.1);
  const Eigen::Vector3i start(1, 1, 1), goal(28, 27, 2);
  int checked = 0;
  for (unsigned seed = 10; seed < 22; ++seed) {
    const RandomWorld w(g, 0.22, seed, {start, goal});
    const Passable p = w.passable();
    const AStarResult r = astar(g, start, goal, p);
    if (r.cells.empty()) continue;
    ++checked;
    const std::vector<Eigen::Vector3d> path = shortcut_path(g, r.cells, p);
    ASSERT_GE(path.size(), 2u);
    EXPECT_LT((path.front() - g.center(start)).norm(), 1e-9);
    EXPECT_LT((path.back() - g.center(goal)).norm(), 1e-9);
    EXPECT_LE(path.size(), r.cells.size());
    EXPECT_LE(polyline_length(path), r.length + 1e-6) << "seed " << seed;
    for (size_t i = 1; i < path.size(); ++i) {
      const auto cell = crosses_blocked(g, path[i - 1], path[i], p);
      EXPECT_FALSE(cell) << "seed " << seed << ": segment from cell " << g.cell_of(path[i - 1]).transpose() << " to "
                         << g.cell_of(path[i]).transpose() << " crosses blocked cell " << cell->transpose();
    }
  }
  EXPECT_GE(checked, 6);
}

TEST(ShortcutPath, OpenSpaceCollapsesToOneSegmentAndCornersAreKept) {
  const GridShape g = grid(20, 20, 1);
  const Passable all = [&](const Eigen::Vector3i& c) { return g.contains(c); };
  const AStarResult r = astar(g, {0, 0, 0}, {19, 7, 0}, all);
  const auto path = shortcut_path(g, r.cells, all);
  ASSERT_EQ(path.size(), 2u);
  EXPECT_NEAR(polyline_length(path), 0.1 * std::sqrt(19.0 * 19.0 + 7.0 * 7.0), 1e-9);
  // An L-shaped corridor: the shortcut cannot cut the inner corner.
  const Passable corridor = [&](const Eigen::Vector3i& c) {
    return g.contains(c) && (c.y() <= 2 || c.x() >= 17);
  };
  const AStarResult rl = astar(g, {0, 0, 0}, {18, 19, 0}, corridor);
  ASSERT_FALSE(rl.cells.empty());
  const auto pl = shortcut_path(g, rl.cells, corridor);
  EXPECT_GE(pl.size(), 3u);
  for (size_t i = 1; i < pl.size(); ++i) EXPECT_FALSE(crosses_blocked(g, pl[i - 1], pl[i], corridor).has_value());
  EXPECT_LE(polyline_length(pl), rl.length + 1e-9);
  EXPECT_TRUE(shortcut_path(g, {}, all).empty());
}

TEST(PolylineLength, SumsSegments) {
  EXPECT_DOUBLE_EQ(polyline_length({}), 0.0);
  EXPECT_DOUBLE_EQ(polyline_length({{1, 2, 3}}), 0.0);
  EXPECT_NEAR(polyline_length({{0, 0, 0}, {3, 4, 0}, {3, 4, 2}}), 7.0, 1e-12);
}

}  // namespace
}  // namespace qnav

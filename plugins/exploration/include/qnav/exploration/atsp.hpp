#pragma once
// The open asymmetric travelling-salesman problem behind FUEL's global exploration tour: a
// path that starts at node 0 (the drone), visits every other node once and does not return.
// cost(i, j) need not equal cost(j, i) (yaw and motion terms make the legs asymmetric); the
// column of node 0 is never used. Debian packages no TSP solver (FUEL calls LKH), so this is
// our own: exact Held-Karp dynamic programming for small instances, and for larger ones an
// iterated local search (nearest-neighbour start, Or-opt segment moves and 2-opt reversals
// evaluated with their asymmetric cost, double-bridge kicks between restarts), deterministic
// for a given seed.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace qnav::exploration {

struct AtspOptions {
  int exact_max = 12;       // Held-Karp when at most this many nodes follow the start (2^n·n² work; 16 at most)
  int restarts = 8;         // local-search restarts from a kicked copy of the best tour
  std::uint64_t seed = 1;   // of the kicks
};

struct AtspTour {
  std::vector<int> order;   // 0 first, then every other node once
  double cost = 0.0;        // sum of cost(order[k], order[k+1])
  bool exact = false;       // solved by Held-Karp (optimal)
};

// Sum of the legs of an open tour. Non-finite costs count as `kUnreachableLeg`.
double open_tour_cost(const Eigen::MatrixXd& cost, const std::vector<int>& order);

// Throws std::invalid_argument when `cost` is not square.
AtspTour solve_open_atsp(const Eigen::MatrixXd& cost, const AtspOptions& options = {});

// A leg that cannot be flown (an infinite path length) costs this much: large enough that a
// tour with fewer such legs always wins, finite so that sums stay comparable.
constexpr double kUnreachableLeg = 1e6;

}  // namespace qnav::exploration

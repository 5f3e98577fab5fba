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

// The same open path scored by its weighted latency instead of its length: the sum over the
// nodes after the start of weight × the time at which the path reaches them,
//     Σ_k w(order[k]) · Σ_{m<k} cost(order[m], order[m+1]).
// When node k's weight is the volume a viewpoint reveals, this is what the area under the
// explored-volume curve loses by reaching it late: for a budget B, that area is
// Σ_k w_k·(B − t_k) = B·Σ w_k − latency. Minimising the length (FUEL's tour) finishes the
// exploration soonest; minimising the latency sees most soonest (the "minimum latency" or
// "travelling repairman" problem, weighted). weight(0), the start's, is never used.
double open_tour_latency(const Eigen::MatrixXd& cost, const Eigen::VectorXd& weight, const std::vector<int>& order);

// Minimises open_tour_latency: Held-Karp up to exact_max (exact: a leg from a path through
// `mask` costs its time × the weight not yet reached), beyond that the ratio rule (next: the
// largest weight per second) improved by Or-opt and 2-opt moves, each costed in full, with
// double-bridge restarts. AtspTour::cost is the latency. Throws std::invalid_argument when
// `cost` is not square, `weight` does not match it, or a weight is negative or not finite.
AtspTour solve_open_latency_tour(const Eigen::MatrixXd& cost, const Eigen::VectorXd& weight,
                                 const AtspOptions& options = {});

// A leg that cannot be flown (an infinite path length) costs this much: large enough that a
// tour with fewer such legs always wins, finite so that sums stay comparable.
constexpr double kUnreachableLeg = 1e6;

}  // namespace qnav::exploration

#include "qnav/exploration/atsp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

namespace qnav::exploration {

namespace {

constexpr double kEps = 1e-9;

// The cost matrix with unflyable legs made finite, and "the end" (no successor) as cost 0.
class Legs {
 public:
  explicit Legs(const Eigen::MatrixXd& cost) : c_(cost) {
    for (Eigen::Index i = 0; i < c_.rows(); ++i)
      for (Eigen::Index j = 0; j < c_.cols(); ++j)
        if (!std::isfinite(c_(i, j))) c_(i, j) = kUnreachableLeg;
  }
  static constexpr int kEnd = -1;
  double operator()(int a, int b) const { return b == kEnd ? 0.0 : c_(a, b); }
  int size() const { return static_cast<int>(c_.rows()); }

 private:
  Eigen::MatrixXd c_;
};

double tour_cost(const Legs& c, const std::vector<int>& t) {
  double s = 0.0;
  for (size_t k = 0; k + 1 < t.size(); ++k) s += c(t[k], t[k + 1]);
  return s;
}

// Held-Karp over the subsets of {1 .. n-1}: best[mask][j] is the cheapest path from 0 through
// exactly `mask`, ending at j. With `weight` the objective is the latency (solve_open_latency_tour):
// a leg flown after reaching exactly `mask` delays every node not in it, so it costs its time ×
// the weight still unreached, which depends on the mask only, and the recursion stays exact.
// Without, every leg costs its time (the tour's length).
AtspTour held_karp(const Legs& c, const std::vector<double>* weight = nullptr) {
  const int m = c.size() - 1;
  AtspTour out;
  out.exact = true;
  if (m <= 0) {
    out.order = {0};
    return out;
  }
  const size_t subsets = size_t{1} << m;
  std::vector<double> reached;  // the weight of each subset
  if (weight) {
    reached.assign(subsets, 0.0);
    for (size_t mask = 1; mask < subsets; ++mask)
      reached[mask] = reached[mask & (mask - 1)] + (*weight)[__builtin_ctzll(mask) + 1];
  }
  const double total = weight ? reached[subsets - 1] : 1.0;
  auto factor = [&](size_t mask) { return weight ? total - reached[mask] : 1.0; };
  std::vector<double> best(subsets * m, std::numeric_limits<double>::infinity());
  std::vector<std::int8_t> parent(subsets * m, -1);
  for (int j = 0; j < m; ++j) best[(size_t{1} << j) * m + j] = c(0, j + 1) * total;
  for (size_t mask = 1; mask < subsets; ++mask) {
    const double f = factor(mask);
    for (int j = 0; j < m; ++j) {
      if (!(mask >> j & 1)) continue;
      const double here = best[mask * m + j];
      if (!std::isfinite(here)) continue;
      for (int k = 0; k < m; ++k) {
        if (mask >> k & 1) continue;
        const size_t next = mask | (size_t{1} << k);
        const double v = here + c(j + 1, k + 1) * f;
        if (v < best[next * m + k] - kEps) {
          best[next * m + k] = v;
          parent[next * m + k] = static_cast<std::int8_t>(j);
        }
      }
    }
  }
  const size_t full = subsets - 1;
  int end = 0;
  for (int j = 1; j < m; ++j)
    if (best[full * m + j] < best[full * m + end] - kEps) end = j;
  out.cost = best[full * m + end];
  std::vector<int> rev;
  size_t mask = full;
  for (int j = end; j >= 0;) {
    rev.push_back(j + 1);
    const int p = parent[mask * m + j];
    mask &= ~(size_t{1} << j);
    j = p;
  }
  out.order.push_back(0);
  out.order.insert(out.order.end(), rev.rbegin(), rev.rend());
  return out;
}

std::vector<int> nearest_neighbour(const Legs& c) {
  const int n = c.size();
  std::vector<int> t{0};
  std::vector<char> used(n, 0);
  used[0] = 1;
  for (int step = 1; step < n; ++step) {
    int best = -1;
    for (int j = 1; j < n; ++j)
      if (!used[j] && (best < 0 || c(t.back(), j) < c(t.back(), best) - kEps)) best = j;
    used[best] = 1;
    t.push_back(best);
  }
  return t;
}

// Moves a segment of 1-3 nodes elsewhere (orientation kept); first improvement.
bool or_opt_pass(const Legs& c, std::vector<int>& t) {
  const int n = static_cast<int>(t.size());
  auto at = [&](int k) { return k < n ? t[k] : Legs::kEnd; };
  for (int len = 1; len <= 3; ++len)
    for (int i = 1; i + len - 1 < n; ++i) {
      const int j = i + len - 1;
      const int p = t[i - 1], q = at(j + 1);
      const double removed = c(p, q) - c(p, t[i]) - c(t[j], q);
      for (int k = 0; k < n; ++k) {
        if (k >= i - 1 && k <= j) continue;
        const int a = t[k], b = at(k + 1);
        const double delta = removed - c(a, b) + c(a, t[i]) + c(t[j], b);
        if (delta < -kEps) {
          std::vector<int> seg(t.begin() + i, t.begin() + j + 1);
          std::vector<int> rest;
          rest.reserve(n);
          for (int r = 0; r < n; ++r) {
            if (r >= i && r <= j) continue;
            rest.push_back(t[r]);
            if (r == k) rest.insert(rest.end(), seg.begin(), seg.end());
          }
          t.swap(rest);
          return true;
        }
      }
    }
  return false;
}

// Reverses t[i..j]; on an asymmetric matrix the reversed inner legs are costed too.
bool two_opt_pass(const Legs& c, std::vector<int>& t) {
  const int n = static_cast<int>(t.size());
  auto at = [&](int k) { return k < n ? t[k] : Legs::kEnd; };
  for (int i = 1; i < n; ++i) {
    double forward = 0.0, backward = 0.0;
    for (int j = i + 1; j < n; ++j) {
      forward += c(t[j - 1], t[j]);
      backward += c(t[j], t[j - 1]);
      const int p = t[i - 1], q = at(j + 1);
      const double delta = c(p, t[j]) + c(t[i], q) - c(p, t[i]) - c(t[j], q) + backward - forward;
      if (delta < -kEps) {
        std::reverse(t.begin() + i, t.begin() + j + 1);
        return true;
      }
    }
  }
  return false;
}

void local_search(const Legs& c, std::vector<int>& t) {
  while (or_opt_pass(c, t) || two_opt_pass(c, t)) {
  }
}

// A C B D from A B C D (cuts after the fixed start): a kick 2-opt and Or-opt cannot undo in
// one move.
std::vector<int> double_bridge(const std::vector<int>& t, std::mt19937_64& rng) {
  const int n = static_cast<int>(t.size());
  std::uniform_int_distribution<int> pick(2, n - 1);
  int cuts[3] = {pick(rng), pick(rng), pick(rng)};
  std::sort(cuts, cuts + 3);
  if (cuts[0] == cuts[1] || cuts[1] == cuts[2]) return t;
  std::vector<int> out(t.begin(), t.begin() + cuts[0]);
  out.insert(out.end(), t.begin() + cuts[1], t.begin() + cuts[2]);
  out.insert(out.end(), t.begin() + cuts[0], t.begin() + cuts[1]);
  out.insert(out.end(), t.begin() + cuts[2], t.end());
  return out;
}

// Iterated local search: `improve` (which returns the objective of the tour it leaves) from
// `start`, then `restarts` double-bridge kicks of the best tour, each improved and kept when
// it is better. Deterministic for options.seed.
template <class Improve>
AtspTour iterated_local_search(std::vector<int> start, const AtspOptions& options, Improve improve) {
  std::vector<int> best = std::move(start);
  double best_value = improve(best);
  std::mt19937_64 rng(options.seed);
  for (int r = 0; r < options.restarts && best.size() >= 5; ++r) {
    std::vector<int> t = double_bridge(best, rng);
    const double v = improve(t);
    if (v < best_value - kEps) {
      best = std::move(t);
      best_value = v;
    }
  }
  AtspTour out;
  out.order = std::move(best);
  out.cost = best_value;
  return out;
}

// ---- Weighted latency (solve_open_latency_tour) ----

double latency_of(const Legs& c, const std::vector<double>& w, const std::vector<int>& t) {
  double clock = 0.0, sum = 0.0;
  for (size_t k = 1; k < t.size(); ++k) {
    clock += c(t[k - 1], t[k]);
    sum += w[t[k]] * clock;
  }
  return sum;
}

// The ratio rule: next, the node with the largest weight per second of its leg (Smith's rule
// for weighted completion times, made greedy); ties to the nearer.
std::vector<int> ratio_start(const Legs& c, const std::vector<double>& w) {
  const int n = c.size();
  std::vector<int> t{0};
  std::vector<char> used(n, 0);
  used[0] = 1;
  for (int step = 1; step < n; ++step) {
    int best = -1;
    double best_ratio = -1.0;
    for (int j = 1; j < n; ++j) {
      if (used[j]) continue;
      const double leg = c(t.back(), j);
      const double ratio = w[j] / std::max(leg, 1e-9);
      if (best < 0 || ratio > best_ratio + kEps || (ratio > best_ratio - kEps && leg < c(t.back(), best) - kEps)) {
        best = j;
        best_ratio = ratio;
      }
    }
    used[best] = 1;
    t.push_back(best);
  }
  return t;
}

// Arrival times along a path, the latency of its first k+1 positions, and the weight from
// position k on: what a move that changes only a window of positions needs.
struct PathTimes {
  std::vector<double> arrive, prefix, weight_from;
  void of(const Legs& c, const std::vector<double>& w, const std::vector<int>& t) {
    const size_t n = t.size();
    arrive.assign(n, 0.0);
    prefix.assign(n, 0.0);
    weight_from.assign(n + 1, 0.0);
    for (size_t k = 1; k < n; ++k) {
      arrive[k] = arrive[k - 1] + c(t[k - 1], t[k]);
      prefix[k] = prefix[k - 1] + w[t[k]] * arrive[k];
    }
    for (size_t k = n; k-- > 0;) weight_from[k] = weight_from[k + 1] + w[t[k]];
  }
};

// The latency of t with positions lo..hi (lo >= 1) replaced by `window`, a reordering of the
// same nodes: the prefix is unchanged, the window is walked, and every node after it arrives
// later (or sooner) by the same shift.
double latency_with_window(const Legs& c, const std::vector<double>& w, const std::vector<int>& t, const PathTimes& pt,
                           int lo, int hi, const std::vector<int>& window) {
  double clock = pt.arrive[lo - 1], sum = pt.prefix[lo - 1];
  int prev = t[lo - 1];
  for (int v : window) {
    clock += c(prev, v);
    sum += w[v] * clock;
    prev = v;
  }
  const int n = static_cast<int>(t.size());
  if (hi + 1 < n) {
    const double shift = clock + c(prev, t[hi + 1]) - pt.arrive[hi + 1];
    sum += (pt.prefix[n - 1] - pt.prefix[hi]) + shift * pt.weight_from[hi + 1];
  }
  return sum;
}

// Or-opt segment moves (1-3 nodes, orientation kept) and 2-opt reversals. A move changes the
// arrival time of every node after it, so there is no constant-time delta as for the length;
// each is costed over the window of positions it reorders (latency_with_window). Every
// improving move found in a sweep is taken; sweeps repeat until none improves.
void latency_local_search(const Legs& c, const std::vector<double>& w, std::vector<int>& t, double& value) {
  const int n = static_cast<int>(t.size());
  PathTimes pt;
  pt.of(c, w, t);
  std::vector<int> window;
  window.reserve(n);
  auto take = [&](int lo, double v) {
    std::copy(window.begin(), window.end(), t.begin() + lo);
    value = v;
    pt.of(c, w, t);
  };
  for (bool improved = true; improved;) {
    improved = false;
    for (int len = 1; len <= 3; ++len)
      for (int i = 1; i + len - 1 < n; ++i) {
        const int j = i + len - 1;
        for (int k = 0; k < n; ++k) {
          if (k >= i - 1 && k <= j) continue;
          window.clear();
          int lo, hi;
          if (k > j) {  // the segment moves forward, behind t[k]
            lo = i;
            hi = k;
            window.insert(window.end(), t.begin() + j + 1, t.begin() + k + 1);
            window.insert(window.end(), t.begin() + i, t.begin() + j + 1);
          } else {  // backward, behind t[k]
            lo = k + 1;
            hi = j;
            window.insert(window.end(), t.begin() + i, t.begin() + j + 1);
            window.insert(window.end(), t.begin() + k + 1, t.begin() + i);
          }
          const double v = latency_with_window(c, w, t, pt, lo, hi, window);
          if (v < value - kEps) {
            take(lo, v);
            improved = true;
          }
        }
      }
    for (int i = 1; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        window.assign(t.rbegin() + (n - 1 - j), t.rbegin() + (n - i));
        const double v = latency_with_window(c, w, t, pt, i, j, window);
        if (v < value - kEps) {
          take(i, v);
          improved = true;
        }
      }
  }
  value = latency_of(c, w, t);  // the sum in one pass, free of the updates' rounding
}

}  // namespace

double open_tour_latency(const Eigen::MatrixXd& cost, const Eigen::VectorXd& weight, const std::vector<int>& order) {
  const std::vector<double> w(weight.data(), weight.data() + weight.size());
  return latency_of(Legs(cost), w, order);
}

AtspTour solve_open_latency_tour(const Eigen::MatrixXd& cost, const Eigen::VectorXd& weight, const AtspOptions& options) {
  if (cost.rows() != cost.cols() || cost.rows() == 0)
    throw std::invalid_argument("solve_open_latency_tour: the cost matrix is " + std::to_string(cost.rows()) + "x" +
                                std::to_string(cost.cols()) + ", expected square and non-empty");
  if (weight.size() != cost.rows())
    throw std::invalid_argument("solve_open_latency_tour: " + std::to_string(weight.size()) + " weights for " +
                                std::to_string(cost.rows()) + " nodes");
  for (Eigen::Index i = 1; i < weight.size(); ++i)
    if (!std::isfinite(weight[i]) || weight[i] < 0)
      throw std::invalid_argument("solve_open_latency_tour: weight " + std::to_string(i) + " is " +
                                  std::to_string(weight[i]) + ", expected finite and >= 0");
  const Legs c(cost);
  std::vector<double> w(weight.data(), weight.data() + weight.size());
  w[0] = 0.0;
  const int n = c.size();
  if (n - 1 <= std::min(options.exact_max, 16)) {
    AtspTour exact = held_karp(c, &w);
    exact.cost = latency_of(c, w, exact.order);  // the sum in one pass, free of the recursion's rounding
    return exact;
  }
  return iterated_local_search(ratio_start(c, w), options, [&](std::vector<int>& t) {
    double v = latency_of(c, w, t);
    latency_local_search(c, w, t, v);
    return v;
  });
}

double open_tour_cost(const Eigen::MatrixXd& cost, const std::vector<int>& order) {
  return tour_cost(Legs(cost), order);
}

AtspTour solve_open_atsp(const Eigen::MatrixXd& cost, const AtspOptions& options) {
  if (cost.rows() != cost.cols() || cost.rows() == 0)
    throw std::invalid_argument("solve_open_atsp: the cost matrix is " + std::to_string(cost.rows()) + "x" +
                                std::to_string(cost.cols()) + ", expected square and non-empty");
  const Legs c(cost);
  const int n = c.size();
  if (n - 1 <= std::min(options.exact_max, 16)) return held_karp(c);
  return iterated_local_search(nearest_neighbour(c), options, [&](std::vector<int>& t) {
    local_search(c, t);
    return tour_cost(c, t);
  });
}

}  // namespace qnav::exploration

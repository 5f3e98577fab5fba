// Kinodynamic hybrid A* (Sec. V.B of "Flying to Image-Specified Objects: 3D Quadrotor Navigation
// via Cross-Graph Memory and Viewpoint Planning"; the search follows FUEL's KinodynamicAstar, the
// bookkeeping is ours).
//
// The model is a double integrator per axis. A primitive holds a constant acceleration `a` for
// `tau` seconds, so velocity is linear in time and its per-axis extremes are at the ends: the
// velocity limit is checked on the end state only. Its cost is (|a|^2 + rho) * tau, the exact
// rho * T + integral |a|^2 of the piece.
//
// Where the time goes is the safety callback (a body-sphere test over the occupancy map costs
// about as much as a hundred voxel look-ups). FUEL checks every generated child before pushing
// it; here a child is checked lazily, when it is popped. On the bench about 8 of the 54
// children of an expansion are ever popped, most failing at their first (end-point) check:
// ~15 calls per expansion, where checking every child would take well over 100. The price is that a child that later proves unsafe may have pruned a safe sibling landing in the
// same cell with a higher cost; the cell is then released so that later arrivals can claim it.
// Like FUEL's, the closed set is a position grid (one state per cell whatever its velocity),
// which makes the search resolution-complete at best.
//
// Two departures from FUEL's settings, both measured on planning/hybrid_astar (10 pairs ~5 m
// apart on the bench apartment's map, body_fits as the check):
//  - The closed-set cell is 0.25 m, not 0.1 m. A primitive moves 0.1 .. 1.2 m, so 0.1 m cells
//    almost never merge states and the search becomes a tree search that fills every pocket in
//    front of a wall: 0.1 m took ~620 expansions per plan on average, 0.25 m ~42, all reached.
//  - The one-shot may be slowed down. From rest to rest the optimal cubic starts with
//    |a| = sqrt(rho) whatever the distance (T^2 = 6 |dp| / sqrt(rho)), 3.2 m/s^2 at rho = 10,
//    above a_max = 2 unless the move is diagonal; FUEL's rule (optimal T or nothing) then needs
//    the search to reach a state from which the shot happens to fit. Trying T up to twice the
//    optimum (shot_stretch) makes most shots from a near state fit; without it 0.25 m cells
//    reached 4 of 10 pairs (the coarse closed set rarely offers the right approach state).
//
// Nothing is allocated per expansion: nodes live in a pool, the open set is a binary heap over
// indices, and the cell table is open-addressed and cleared by bumping a generation stamp. The
// buffers are per thread and kept between calls.
#include "qnav/trajectory/kinodynamic_astar.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <sstream>
#include <string>

#include "qnav/error.hpp"

namespace qnav {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
constexpr double kLimitSlack = 1e-6;  // limits compare with this slack (rounding of end states)

// ---------------------------------------------------------------------------------------------
// Options

void require(bool ok, const char* name, double value, const char* rule) {
  if (ok) return;
  std::ostringstream s;
  s << "kinodynamic_astar: option " << name << " = " << value << " is invalid: " << rule;
  throw Error(s.str());
}

void validate(const KinodynamicOptions& o, double sample_dt, const PositionCheck& safe) {
  const auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  const auto non_negative = [](double x) { return std::isfinite(x) && x >= 0.0; };
  require(positive(o.v_max), "v_max", o.v_max, "must be > 0");
  require(positive(o.a_max), "a_max", o.a_max, "must be > 0");
  require(positive(o.max_tau), "max_tau", o.max_tau, "must be > 0");
  // The input lattice is (accel_steps + 1)^3 per duration; beyond 16 it is no longer a search.
  require(o.accel_steps >= 1 && o.accel_steps <= 16, "accel_steps", o.accel_steps, "must be in 1 .. 16");
  require(o.tau_steps >= 1 && o.tau_steps <= 16, "tau_steps", o.tau_steps, "must be in 1 .. 16");
  // rho = 0 would make the optimal one-shot infinitely slow.
  require(positive(o.time_weight), "time_weight", o.time_weight, "must be > 0");
  require(non_negative(o.heuristic_weight), "heuristic_weight", o.heuristic_weight, "must be >= 0");
  require(positive(o.resolution), "resolution", o.resolution, "must be > 0");
  require(non_negative(o.time_resolution), "time_resolution", o.time_resolution, "must be >= 0");
  require(positive(o.check_step), "check_step", o.check_step, "must be > 0");
  require(non_negative(o.goal_tolerance), "goal_tolerance", o.goal_tolerance, "must be >= 0");
  require(non_negative(o.shot_distance), "shot_distance", o.shot_distance, "must be >= 0");
  require(std::isfinite(o.shot_stretch) && o.shot_stretch >= 1.0, "shot_stretch", o.shot_stretch, "must be >= 1");
  require(o.max_expansions >= 1, "max_expansions", static_cast<double>(o.max_expansions), "must be >= 1");
  if (!(std::isfinite(sample_dt) && sample_dt > 0.0)) {
    std::ostringstream s;
    s << "kinodynamic_astar: sample_dt = " << sample_dt << " is invalid: must be > 0";
    throw Error(s.str());
  }
  if (!safe) throw Error("kinodynamic_astar: the safety callback is empty");
}

// ---------------------------------------------------------------------------------------------
// The double-integrator two-point problem. For a fixed T the optimal control from (p0, v0) to
// (p1, v1) is a cubic polynomial; with dp = p1 - p0 its cost is
//   J(T) = rho T + gamma / T + beta / T^2 + alpha / T^3,
//   alpha = 12 |dp|^2,  beta = -12 dp . (v0 + v1),  gamma = 4 (|v0|^2 + v0 . v1 + |v1|^2),
// and dJ/dT = 0 is the quartic rho T^4 - gamma T^2 - 2 beta T - 3 alpha = 0 (no cubic term).

struct Coefficients {
  double alpha, beta, gamma;
};

Coefficients coefficients(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& p1,
                          const Eigen::Vector3d& v1) {
  const Eigen::Vector3d dp = p1 - p0;
  return {12.0 * dp.squaredNorm(), -12.0 * dp.dot(v0 + v1), 4.0 * (v0.squaredNorm() + v0.dot(v1) + v1.squaredNorm())};
}

double cost_at(const Coefficients& c, double rho, double T) {
  const double inv = 1.0 / T;
  return rho * T + ((c.alpha * inv + c.beta) * inv + c.gamma) * inv;
}

// One Newton step on a polynomial kept only when it reduces the residual (a step near a double
// root may jump away).
template <class F, class DF>
double polish(double x, const F& f, const DF& df, int iterations) {
  double fx = f(x);
  for (int i = 0; i < iterations && fx != 0.0; ++i) {
    const double d = df(x);
    if (d == 0.0 || !std::isfinite(d)) break;
    const double y = x - fx / d, fy = f(y);
    if (!(std::abs(fy) < std::abs(fx))) break;
    x = y;
    fx = fy;
  }
  return x;
}

// The largest real root of x^3 + a x^2 + b x + c (trigonometric form when there are three real
// roots, Cardano's otherwise).
double largest_cubic_root(double a, double b, double c) {
  const double q = (a * a - 3.0 * b) / 9.0, r = (2.0 * a * a * a - 9.0 * a * b + 27.0 * c) / 54.0;
  const double q3 = q * q * q;
  double x;
  if (r * r < q3) {
    const double theta = std::acos(std::clamp(r / std::sqrt(q3), -1.0, 1.0));
    const double m = -2.0 * std::sqrt(q);
    x = -kInf;
    for (int k = 0; k < 3; ++k) x = std::max(x, m * std::cos((theta + 2.0 * kPi * k) / 3.0) - a / 3.0);
  } else {
    const double u = -std::copysign(std::cbrt(std::abs(r) + std::sqrt(r * r - q3)), r);
    x = u + (u != 0.0 ? q / u : 0.0) - a / 3.0;
  }
  return polish(
      x, [&](double t) { return ((t + a) * t + b) * t + c; }, [&](double t) { return (3.0 * t + 2.0 * a) * t + b; }, 3);
}

// The positive real roots of t^4 + p t^2 + q t + r (r <= 0 here) by Ferrari's method: with m a
// positive root of the resolvent cubic, the quartic splits into two quadratics. Returns the count.
int positive_quartic_roots(double p, double q, double r, double roots[4]) {
  double candidates[4];
  int n = 0;
  // The real roots of t^2 + b t + c, in the cancellation-free form.
  const auto quadratic = [&](double b, double c) {
    double d = b * b - 4.0 * c;
    if (d < 0.0) return;
    const double s = -0.5 * (b + std::copysign(std::sqrt(d), b));
    candidates[n++] = s;
    if (s != 0.0) candidates[n++] = c / s;
  };
  const double scale = 1.0 + std::abs(p) + std::sqrt(std::abs(r));
  if (std::abs(q) <= 1e-14 * scale * scale * scale) {
    // Biquadratic: t^2 = z with z^2 + p z + r = 0.
    double zs[2];
    int nz = 0;
    const double d = p * p - 4.0 * r;
    if (d >= 0.0) {
      const double s = -0.5 * (p + std::copysign(std::sqrt(d), p));
      zs[nz++] = s;
      if (s != 0.0) zs[nz++] = r / s;
    }
    for (int i = 0; i < nz; ++i)
      if (zs[i] > 0.0) candidates[n++] = std::sqrt(zs[i]);
  } else {
    // t^4 + p t^2 + q t + r = (t^2 + p/2 + m)^2 - 2m (t - q / (4m))^2 when
    // m^3 + p m^2 + (p^2/4 - r) m - q^2/8 = 0, which has a positive root since q != 0.
    const double m = largest_cubic_root(p, 0.25 * p * p - r, -0.125 * q * q);
    if (m > 0.0) {
      const double s = std::sqrt(2.0 * m), k = 0.5 * q / s;
      quadratic(-s, 0.5 * p + m + k);
      quadratic(s, 0.5 * p + m - k);
    }
  }
  const auto f = [&](double t) { return ((t * t + p) * t + q) * t + r; };
  const auto df = [&](double t) { return (4.0 * t * t + 2.0 * p) * t + q; };
  int count = 0;
  for (int i = 0; i < n; ++i) {
    const double t = polish(candidates[i], f, df, 4);
    if (t > 0.0 && std::isfinite(t)) roots[count++] = t;
  }
  if (count == 0 && r < 0.0) {
    // f(0) = r < 0 and f grows without bound: a positive root exists. Only reached if rounding
    // defeated the closed form; bisection is slow but certain.
    double lo = 0.0, hi = 1.0;
    while (f(hi) < 0.0) hi *= 2.0;
    for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
      const double mid = 0.5 * (lo + hi);
      (f(mid) < 0.0 ? lo : hi) = mid;
    }
    roots[count++] = 0.5 * (lo + hi);
  }
  return count;
}

DoubleIntegratorOptimum optimum(const Coefficients& c, double rho) {
  // Already at the goal state: J = rho T, infimum 0 at T = 0.
  if (c.alpha <= 0.0 && c.gamma <= 0.0) return {0.0, 0.0};
  double roots[4];
  const int n = positive_quartic_roots(-c.gamma / rho, -2.0 * c.beta / rho, -3.0 * c.alpha / rho, roots);
  DoubleIntegratorOptimum best{kInf, 0.0};
  // J tends to +infinity at both ends of (0, inf), so its minimum is at one of the stationary points.
  for (int i = 0; i < n; ++i) {
    const double j = cost_at(c, rho, roots[i]);
    if (j < best.cost) best = {j, roots[i]};
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// Trajectory pieces: p(s) = p0 + v0 s + c2 s^2 + c3 s^3 for s in [0, T] (a primitive has
// c2 = a / 2, c3 = 0; the one-shot is the full cubic).

struct Piece {
  Eigen::Vector3d p0, v0, c2, c3;
  double T;
  Eigen::Vector3d position(double s) const { return p0 + s * (v0 + s * (c2 + s * c3)); }
  Eigen::Vector3d velocity(double s) const { return v0 + s * (2.0 * c2 + 3.0 * s * c3); }
  Eigen::Vector3d acceleration(double s) const { return 2.0 * c2 + 6.0 * s * c3; }
};

// The optimal-for-T cubic from (p0, v0) to (p1, v1).
Piece shot_piece(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& p1,
                 const Eigen::Vector3d& v1, double T) {
  const Eigen::Vector3d d = p1 - p0 - v0 * T, e = v1 - v0;
  return {p0, v0, (3.0 * d - e * T) / (T * T), (e * T - 2.0 * d) / (T * T * T), T};
}

// Per-axis limits along a cubic: acceleration is linear (extremes at the ends), velocity is
// quadratic (extremes at the ends or at its vertex).
bool within_limits(const Piece& c, double v_max, double a_max) {
  for (int i = 0; i < 3; ++i) {
    const double a0 = 2.0 * c.c2[i], a1 = a0 + 6.0 * c.c3[i] * c.T;
    if (std::abs(a0) > a_max + kLimitSlack || std::abs(a1) > a_max + kLimitSlack) return false;
    const double v1 = c.v0[i] + c.T * (2.0 * c.c2[i] + 3.0 * c.T * c.c3[i]);
    if (std::abs(v1) > v_max + kLimitSlack) return false;
    if (c.c3[i] != 0.0) {
      const double s = -c.c2[i] / (3.0 * c.c3[i]);
      if (s > 0.0 && s < c.T && std::abs(c.v0[i] + s * (2.0 * c.c2[i] + 3.0 * s * c.c3[i])) > v_max + kLimitSlack)
        return false;
    }
  }
  return true;
}

// How many evenly spaced checks keep consecutive checked points at most `spacing` metres apart
// along the piece: its length is at most T times the norm of the per-axis speed maxima (each at
// an end or at the vertex of that axis' quadratic velocity).
int check_count(const Piece& c, double spacing) {
  Eigen::Vector3d peak;
  for (int i = 0; i < 3; ++i) {
    double m = std::max(std::abs(c.v0[i]), std::abs(c.v0[i] + c.T * (2.0 * c.c2[i] + 3.0 * c.T * c.c3[i])));
    if (c.c3[i] != 0.0) {
      const double s = -c.c2[i] / (3.0 * c.c3[i]);
      if (s > 0.0 && s < c.T) m = std::max(m, std::abs(c.v0[i] + s * (2.0 * c.c2[i] + 3.0 * s * c.c3[i])));
    }
    peak[i] = m;
  }
  const double n = std::ceil(peak.norm() * c.T / spacing - 1e-9);
  return n < 1.0 ? 1 : n > 1e6 ? 1000000 : static_cast<int>(n);
}

// Calls ok(k) for k = 1 .. n-1 (and first k = n when `with_end`) in coarse-to-fine order, so
// that a piece crossing an obstacle fails after a few calls; false at the first failure.
template <class Ok>
bool coarse_to_fine(int n, bool with_end, const Ok& ok) {
  if (with_end && !ok(n)) return false;
  int top = 1;
  while (2 * top < n) top *= 2;  // largest power of two below n
  for (int step = top; step >= 1; step /= 2)
    for (int k = step; k < n; k += 2 * step)  // odd multiples of step: each k exactly once
      if (!ok(k)) return false;
  return true;
}

// ---------------------------------------------------------------------------------------------
// Search bookkeeping

struct CellKey {
  std::int32_t x, y, z, t;
  bool operator==(const CellKey& o) const { return x == o.x && y == o.y && z == o.z && t == o.t; }
};

std::uint64_t hash_key(const CellKey& k) {
  const auto u = [](std::int32_t v) { return static_cast<std::uint64_t>(static_cast<std::uint32_t>(v)); };
  std::uint64_t h = u(k.x) * 0x9E3779B97F4A7C15ull;
  h ^= u(k.y) * 0xC2B2AE3D27D4EB4Full;
  h ^= u(k.z) * 0x165667B19E3779F9ull;
  h ^= u(k.t) * 0x27D4EB2F165667C5ull;
  return h ^ (h >> 31);
}

// Open addressing with linear probing; entries are never removed within a search, and reset()
// forgets them all by bumping the generation stamp instead of touching the slots.
class CellTable {
 public:
  struct Entry {
    CellKey key{0, 0, 0, 0};
    std::uint32_t stamp = 0;
    bool closed = false;
    double g = kInf;  // the lowest cost of a state pushed into this cell and not found unsafe
  };

  void reset() {
    if (slots_.empty()) slots_.resize(size_t{1} << 12);
    if (++stamp_ == 0) {  // wrapped: old stamps could alias
      for (auto& e : slots_) e.stamp = 0;
      stamp_ = 1;
    }
    used_ = 0;
  }
  // The entry of `k`, created open with g = inf if new. Valid until the next call.
  Entry& at(const CellKey& k) {
    if (2 * (used_ + 1) > slots_.size()) grow();
    const size_t mask = slots_.size() - 1;
    for (size_t i = hash_key(k) & mask;; i = (i + 1) & mask) {
      Entry& e = slots_[i];
      if (e.stamp != stamp_) {
        e = Entry{k, stamp_, false, kInf};
        ++used_;
        return e;
      }
      if (e.key == k) return e;
    }
  }
  size_t capacity() const { return slots_.size(); }
  void release() {
    slots_.clear();
    slots_.shrink_to_fit();
    stamp_ = 0;
    used_ = 0;
  }

 private:
  void grow() {
    std::vector<Entry> old(slots_.size() * 2);
    old.swap(slots_);
    const size_t mask = slots_.size() - 1;
    for (const Entry& e : old) {
      if (e.stamp != stamp_) continue;
      size_t i = hash_key(e.key) & mask;
      while (slots_[i].stamp == stamp_) i = (i + 1) & mask;
      slots_[i] = e;
    }
  }

  std::vector<Entry> slots_;
  std::uint32_t stamp_ = 0;
  size_t used_ = 0;
};

struct Node {
  Eigen::Vector3d p, v;  // state at the end of the primitive
  Eigen::Vector3d a;     // the primitive's input (unused at the start)
  double tau = 0.0;      // the primitive's duration (0 at the start)
  double g = 0.0, t = 0.0;
  CellKey key{0, 0, 0, 0};
  std::int32_t parent = -1;
};

struct HeapItem {
  double f;
  std::int32_t node;
};
// std heap functions keep the largest first; this makes them keep the smallest f first.
bool later(const HeapItem& a, const HeapItem& b) { return a.f > b.f; }

struct Workspace {
  std::vector<Node> nodes;
  std::vector<HeapItem> heap;
  CellTable cells;
  std::vector<Eigen::Vector3d> inputs;
  std::vector<double> taus;
  std::vector<std::int32_t> chain;
  std::vector<Piece> pieces;
  bool busy = false;

  // A search that grew the buffers far beyond a normal plan gives the memory back.
  void trim() {
    constexpr size_t kKeepNodes = size_t{1} << 17;
    if (nodes.capacity() > kKeepNodes) std::vector<Node>().swap(nodes);
    if (heap.capacity() > kKeepNodes) std::vector<HeapItem>().swap(heap);
    if (cells.capacity() > 4 * kKeepNodes) cells.release();
  }
};

// The thread's buffers, or a fresh set when a safety callback re-enters the search.
class WorkspaceLease {
 public:
  WorkspaceLease() {
    thread_local Workspace shared;
    if (!shared.busy) {
      ws_ = &shared;
    } else {
      local_ = std::make_unique<Workspace>();
      ws_ = local_.get();
    }
    ws_->busy = true;
  }
  ~WorkspaceLease() {
    ws_->busy = false;
    ws_->trim();
  }
  WorkspaceLease(const WorkspaceLease&) = delete;
  WorkspaceLease& operator=(const WorkspaceLease&) = delete;
  Workspace& operator*() const { return *ws_; }

 private:
  Workspace* ws_ = nullptr;
  std::unique_ptr<Workspace> local_;
};

}  // namespace

DoubleIntegratorOptimum double_integrator_optimum(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                                                  const Eigen::Vector3d& p1, const Eigen::Vector3d& v1,
                                                  double time_weight) {
  require(std::isfinite(time_weight) && time_weight > 0.0, "time_weight", time_weight, "must be > 0");
  return optimum(coefficients(p0, v0, p1, v1), time_weight);
}

double double_integrator_cost(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& p1,
                              const Eigen::Vector3d& v1, double duration, double time_weight) {
  return cost_at(coefficients(p0, v0, p1, v1), time_weight, duration);
}

KinodynamicResult kinodynamic_astar(const Eigen::Vector3d& start_p, const Eigen::Vector3d& start_v,
                                    const Eigen::Vector3d& start_a, const Eigen::Vector3d& goal_p,
                                    const Eigen::Vector3d& goal_v, const PositionCheck& safe,
                                    const KinodynamicOptions& o, double sample_dt) {
  validate(o, sample_dt, safe);
  KinodynamicResult out;
  if (!start_p.allFinite() || !start_v.allFinite() || !start_a.allFinite() || !goal_p.allFinite() ||
      !goal_v.allFinite())
    return out;
  // No path can end at a velocity beyond the limit.
  if ((goal_v.array().abs() > o.v_max + kLimitSlack).any()) return out;

  const auto check = [&](const Eigen::Vector3d& p) {
    ++out.safety_checks;
    return safe(p);
  };
  if (!check(start_p) || !check(goal_p)) return out;

  WorkspaceLease lease;
  Workspace& w = *lease;
  w.nodes.clear();
  w.heap.clear();
  w.cells.reset();

  // The input lattice and the durations (rebuilt into kept buffers: no allocation once warm).
  w.inputs.clear();
  const int na = o.accel_steps;
  for (int i = 0; i <= na; ++i)
    for (int j = 0; j <= na; ++j)
      for (int k = 0; k <= na; ++k)
        w.inputs.emplace_back(Eigen::Vector3d(i, j, k) * (2.0 * o.a_max / na) - Eigen::Vector3d::Constant(o.a_max));
  w.taus.clear();
  for (int k = 1; k <= o.tau_steps; ++k) w.taus.push_back(o.max_tau * k / o.tau_steps);
  const size_t lattice_inputs = w.inputs.size();
  // The vehicle's current acceleration, offered to the first expansion only (FUEL's initial
  // search uses it so that the path continues what the vehicle does).
  w.inputs.push_back(start_a.cwiseMax(-o.a_max).cwiseMin(o.a_max));

  const double rho = o.time_weight, lambda = o.heuristic_weight;
  // Checks every check_step seconds at full speed, as far apart in metres when slower: the
  // spatial density is what safety needs, and slow pieces would otherwise cost as many calls.
  const double spacing = o.v_max * o.check_step;
  const double inv_res = 1.0 / o.resolution;
  // Cells are centred on the start so that small first moves leave its cell symmetrically.
  // (Clamped so that the conversion stays defined however far a state flies.)
  const auto cell = [](double x) { return static_cast<std::int32_t>(std::clamp(std::floor(x), -2e9, 2e9)); };
  const auto key_of = [&](const Eigen::Vector3d& p, double t) {
    const Eigen::Vector3d c = ((p - start_p) * inv_res).array() + 0.5;
    return CellKey{cell(c.x()), cell(c.y()), cell(c.z()), o.time_resolution > 0.0 ? cell(t * o.time_resolution) : 0};
  };
  const auto heuristic = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
    return optimum(coefficients(p, v, goal_p, goal_v), rho);
  };

  {
    Node s;
    s.p = start_p;
    s.v = start_v;
    s.a = Eigen::Vector3d::Zero();
    s.key = key_of(start_p, 0.0);
    w.nodes.push_back(s);
    w.cells.at(s.key).g = 0.0;
    w.heap.push_back({lambda * heuristic(start_p, start_v).cost, 0});
  }

  std::int32_t terminal = -1, near = -1;
  double near_distance = kInf;
  Piece shot{};
  bool shot_found = false;

  while (!w.heap.empty()) {
    std::pop_heap(w.heap.begin(), w.heap.end(), later);
    const std::int32_t id = w.heap.back().node;
    w.heap.pop_back();
    const Node cur = w.nodes[static_cast<size_t>(id)];  // a copy: pushing children may move the pool
    if (w.cells.at(cur.key).closed) continue;

    // Lazy safety check of the primitive that led here (the start was checked above).
    if (cur.parent >= 0) {
      const Node& par = w.nodes[static_cast<size_t>(cur.parent)];
      const Piece piece{par.p, par.v, 0.5 * cur.a, Eigen::Vector3d::Zero(), cur.tau};
      const int n = check_count(piece, spacing);
      if (!coarse_to_fine(n, true, [&](int k) { return check(piece.position(cur.tau * k / n)); })) {
        CellTable::Entry& e = w.cells.at(cur.key);
        if (e.g >= cur.g) e.g = kInf;  // released: other states may claim the cell
        continue;
      }
    }
    w.cells.at(cur.key).closed = true;
    if (out.expansions >= o.max_expansions) break;
    ++out.expansions;

    const double distance = (cur.p - goal_p).norm();
    if (distance <= o.shot_distance) {
      const DoubleIntegratorOptimum best = heuristic(cur.p, cur.v);
      if (best.duration <= 1e-9) {  // already at the goal state
        terminal = id;
        shot_found = true;
        shot = Piece{cur.p, cur.v, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0};
        break;
      }
      // The optimal duration first; when that cubic breaks a limit, a few longer ones (slower
      // cubics need less acceleration), the first within the limits is checked for safety.
      Piece c{};
      bool fits = false;
      for (double stretch = 1.0; stretch <= o.shot_stretch + 1e-9 && !fits; stretch *= 1.25) {
        c = shot_piece(cur.p, cur.v, goal_p, goal_v, best.duration * stretch);
        fits = within_limits(c, o.v_max, o.a_max);
      }
      if (fits) {
        const int n = check_count(c, spacing);
        // The goal itself was checked above.
        if (coarse_to_fine(n, false, [&](int k) { return check(c.position(c.T * k / n)); })) {
          terminal = id;
          shot_found = true;
          shot = c;
          break;
        }
      }
    }
    if (id != 0 && distance <= o.goal_tolerance && distance < near_distance) {  // a fallback must move
      near = id;
      near_distance = distance;
    }

    const size_t input_count = id == 0 ? lattice_inputs + 1 : lattice_inputs;
    for (size_t ia = 0; ia < input_count; ++ia) {
      const Eigen::Vector3d& a = w.inputs[ia];
      const double step_cost = a.squaredNorm() + rho;
      for (const double tau : w.taus) {
        const Eigen::Vector3d v = cur.v + a * tau;
        if ((v.array().abs() > o.v_max + kLimitSlack).any()) continue;
        const Eigen::Vector3d p = cur.p + tau * (cur.v + 0.5 * tau * a);
        const double t = cur.t + tau, g = cur.g + step_cost * tau;
        const CellKey key = key_of(p, t);
        CellTable::Entry& e = w.cells.at(key);
        // FUEL's pruning: one state per cell, the cheapest (the parent's own cell is closed).
        if (e.closed || e.g <= g) continue;
        e.g = g;
        Node child;
        child.p = p;
        child.v = v;
        child.a = a;
        child.tau = tau;
        child.g = g;
        child.t = t;
        child.key = key;
        child.parent = id;
        const double h = heuristic(p, v).cost;
        w.heap.push_back({g + lambda * h, static_cast<std::int32_t>(w.nodes.size())});
        w.nodes.push_back(child);
        std::push_heap(w.heap.begin(), w.heap.end(), later);
      }
    }
  }

  const std::int32_t last = shot_found ? terminal : near;
  if (last < 0) return out;

  // The pieces from the start to `last`, then the one-shot.
  w.chain.clear();
  for (std::int32_t i = last; i > 0; i = w.nodes[static_cast<size_t>(i)].parent) w.chain.push_back(i);
  w.pieces.clear();
  for (auto it = w.chain.rbegin(); it != w.chain.rend(); ++it) {
    const Node& n = w.nodes[static_cast<size_t>(*it)];
    const Node& par = w.nodes[static_cast<size_t>(n.parent)];
    w.pieces.push_back({par.p, par.v, 0.5 * n.a, Eigen::Vector3d::Zero(), n.tau});
  }
  const Node& end = w.nodes[static_cast<size_t>(last)];
  out.cost = end.g;
  out.duration = end.t;
  if (shot_found && shot.T > 0.0) {
    w.pieces.push_back(shot);
    out.duration += shot.T;
    out.cost += cost_at(coefficients(shot.p0, shot.v0, goal_p, goal_v), rho, shot.T);
  }
  out.reached = shot_found;

  // Uniform samples including both ends: N = ceil(duration / sample_dt) steps.
  const int steps = std::max(1, static_cast<int>(std::ceil(out.duration / sample_dt - 1e-9)));
  out.sample_dt = out.duration > 0.0 ? out.duration / steps : sample_dt;
  const int count = out.duration > 0.0 ? steps + 1 : 1;
  out.positions.reserve(static_cast<size_t>(count));
  out.velocities.reserve(static_cast<size_t>(count));
  out.accelerations.reserve(static_cast<size_t>(count));
  if (w.pieces.empty()) {  // the start is the goal state
    out.positions.push_back(start_p);
    out.velocities.push_back(start_v);
    out.accelerations.push_back(Eigen::Vector3d::Zero());
    return out;
  }
  size_t piece = 0;
  double piece_start = 0.0;
  for (int k = 0; k < count; ++k) {
    const double t = k == count - 1 ? out.duration : k * out.sample_dt;
    while (piece + 1 < w.pieces.size() && t >= piece_start + w.pieces[piece].T) {
      piece_start += w.pieces[piece].T;
      ++piece;
    }
    const Piece& pc = w.pieces[piece];
    const double s = std::clamp(t - piece_start, 0.0, pc.T);
    out.positions.push_back(pc.position(s));
    out.velocities.push_back(pc.velocity(s));
    out.accelerations.push_back(pc.acceleration(s));
  }
  out.positions.front() = start_p;  // exactly, not up to rounding
  out.velocities.front() = start_v;
  if (out.reached) {
    out.positions.back() = goal_p;
    out.velocities.back() = goal_v;
  }
  return out;
}

}  // namespace qnav

// B-spline optimisation of Eq. 5 of "Flying to Image-Specified Objects: 3D Quadrotor Navigation
// via Cross-Graph Memory and Viewpoint Planning" (Sec. V.B) plus FUEL's distance term, in Ceres.
//
// Solver choice: ceres::GradientProblem (L-BFGS with an analytic gradient) rather than a
// ceres::Problem of residual blocks. J is a sum of squares, so a Gauss-Newton / LM Problem
// would be possible, but each of its iterations assembles a Jacobian over a few hundred residual
// blocks (one virtual call each) and factorises a linear system; the hinge residuals switch on
// and off, which also hurts Gauss-Newton steps. One analytic FirstOrderFunction evaluates all
// terms in one pass over the segments (about a hundred samples for a 5 m plan, a few
// microseconds), and L-BFGS needs only cost + gradient, which is what FUEL and EGO-Planner do
// too (they use L-BFGS through NLopt / their own L-BFGS). Plain L-BFGS on the control points
// crawls on the ill-conditioned jerk term, so the solver works in preconditioned coordinates
// (BandedCholesky below): 30-40 iterations and well under a millisecond for a 5 m plan, inside
// the 2 ms goal. phi(z) = max(0, z)^2 is C1, which L-BFGS's line search tolerates.
#include "qnav/trajectory/bspline_optimizer.hpp"

#include <glog/logging.h>
#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <sstream>
#include <vector>

#include "qnav/error.hpp"

namespace qnav {

namespace {

constexpr double kM[4][4] = {{1.0 / 6, 4.0 / 6, 1.0 / 6, 0.0},
                             {-3.0 / 6, 0.0, 3.0 / 6, 0.0},
                             {3.0 / 6, -6.0 / 6, 3.0 / 6, 0.0},
                             {-1.0 / 6, 3.0 / 6, -3.0 / 6, 1.0 / 6}};

void validate(const BsplineOptimizerOptions& o) {
  auto fail = [](const std::string& what, double v) {
    std::ostringstream os;
    os << "BsplineOptimizerOptions: " << what << ", got " << v;
    throw Error(os.str());
  };
  if (!(o.v_max > 0.0) || !std::isfinite(o.v_max)) fail("v_max must be finite and > 0", o.v_max);
  if (!(o.a_max > 0.0) || !std::isfinite(o.a_max)) fail("a_max must be finite and > 0", o.a_max);
  if (!std::isfinite(o.safe_distance)) fail("safe_distance must be finite", o.safe_distance);
  if (o.samples_per_interval < 1) fail("samples_per_interval must be >= 1", o.samples_per_interval);
  const std::pair<const char*, double> w[] = {{"weights.jerk", o.weights.jerk},
                                              {"weights.velocity", o.weights.velocity},
                                              {"weights.acceleration", o.weights.acceleration},
                                              {"weights.distance", o.weights.distance},
                                              {"weights.end_position", o.weights.end_position}};
  for (const auto& [name, v] : w)
    if (!(v >= 0.0) || !std::isfinite(v)) fail(std::string(name) + " must be finite and >= 0", v);
  if (o.max_iterations < 0) fail("max_iterations must be >= 0", o.max_iterations);
  if (!(o.function_tolerance > 0.0) || !std::isfinite(o.function_tolerance))
    fail("function_tolerance must be finite and > 0", o.function_tolerance);
}

// Basis weights of position, velocity and acceleration at the midpoint-rule samples of one
// segment (identical for every segment of a uniform spline, so computed once per evaluation).
struct SampleBasis {
  std::vector<std::array<double, 4>> p, v, a;
  explicit SampleBasis(int samples, double ts) : p(samples), v(samples), a(samples) {
    for (int k = 0; k < samples; ++k) {
      const double s = (k + 0.5) / samples;
      for (int m = 0; m < 4; ++m) {
        p[k][m] = kM[0][m] + s * kM[1][m] + s * s * kM[2][m] + s * s * s * kM[3][m];
        v[k][m] = (kM[1][m] + 2.0 * s * kM[2][m] + 3.0 * s * s * kM[3][m]) / ts;
        a[k][m] = (2.0 * kM[2][m] + 6.0 * s * kM[3][m]) / (ts * ts);
      }
    }
  }
};

BsplineCostTerms evaluate(const Eigen::MatrixX3d& q, double ts, const DistanceQuery& distance,
                          const BsplineOptimizerOptions& o, const SampleBasis& basis, const Eigen::Vector3d& end_target,
                          Eigen::MatrixX3d* grad) {
  const int n_seg = static_cast<int>(q.rows()) - 3;
  const int S = o.samples_per_interval;
  const double w = ts / S;  // quadrature weight of one sample
  const BsplineCostWeights& lw = o.weights;
  const bool use_distance = distance && lw.distance > 0.0;
  BsplineCostTerms c;
  if (grad) grad->setZero(q.rows(), 3);
  const double jerk_coeff[4] = {-1.0, 3.0, -3.0, 1.0};
  const double inv_ts3 = 1.0 / (ts * ts * ts);
  for (int i = 0; i < n_seg; ++i) {
    const Eigen::Vector3d q0 = q.row(i).transpose(), q1 = q.row(i + 1).transpose(), q2 = q.row(i + 2).transpose(),
                          q3 = q.row(i + 3).transpose();
    // Jerk is constant on the segment: its integral is exact, ts * |j|^2.
    if (lw.jerk > 0.0) {
      const Eigen::Vector3d j = (q3 - q0 + 3.0 * (q1 - q2)) * inv_ts3;
      c.jerk += lw.jerk * ts * j.squaredNorm();
      if (grad) {
        const Eigen::RowVector3d g = (2.0 * lw.jerk * ts * inv_ts3) * j.transpose();
        for (int m = 0; m < 4; ++m) grad->row(i + m) += jerk_coeff[m] * g;
      }
    }
    for (int k = 0; k < S; ++k) {
      // Eq. 5's hinge φ(|x| - limit) on speed and acceleration, with its gradient.
      auto hinge = [&](const auto& b, double weight, double limit, double& term) {
        const Eigen::Vector3d x = b[0] * q0 + b[1] * q1 + b[2] * q2 + b[3] * q3;
        const double n = x.norm(), e = n - limit;
        if (e <= 0.0) return;
        term += weight * w * e * e;
        if (grad) {
          const Eigen::RowVector3d g = (2.0 * weight * w * e / n) * x.transpose();
          for (int m = 0; m < 4; ++m) grad->row(i + m) += b[m] * g;
        }
      };
      if (lw.velocity > 0.0) hinge(basis.v[k], lw.velocity, o.v_max, c.velocity);
      if (lw.acceleration > 0.0) hinge(basis.a[k], lw.acceleration, o.a_max, c.acceleration);
      if (use_distance) {
        const auto& b = basis.p[k];
        const Eigen::Vector3d p = b[0] * q0 + b[1] * q1 + b[2] * q2 + b[3] * q3;
        Eigen::Vector3d gd = Eigen::Vector3d::Zero();
        const double d = distance(p, grad ? &gd : nullptr);
        const double e = o.safe_distance - d;
        if (e > 0.0) {
          c.distance += lw.distance * w * e * e;
          if (grad) {
            const Eigen::RowVector3d g = (-2.0 * lw.distance * w * e) * gd.transpose();
            for (int m = 0; m < 4; ++m) grad->row(i + m) += b[m] * g;
          }
        }
      }
    }
  }
  if (o.end_mode == BsplineOptimizerOptions::EndMode::soft_position && lw.end_position > 0.0) {
    const int N = static_cast<int>(q.rows());
    const Eigen::Vector3d pe = (q.row(N - 3) + 4.0 * q.row(N - 2) + q.row(N - 1)).transpose() / 6.0;
    const Eigen::Vector3d r = pe - end_target;
    c.end_position = lw.end_position * r.squaredNorm();
    if (grad) {
      const Eigen::RowVector3d g = (2.0 * lw.end_position / 6.0) * r.transpose();
      grad->row(N - 3) += g;
      grad->row(N - 2) += 4.0 * g;
      grad->row(N - 1) += g;
    }
  }
  return c;
}

// Cholesky factor L (lower, bandwidth 3) of the Hessian of the quadratic part of J (jerk, and
// the soft end cost) over the free control points, the same for x, y and z.
//
// Why: the jerk term's Hessian is a third-difference operator scaled by 1 / ts^5, with a
// condition number of ~1e6 for twenty free points, on which plain L-BFGS crawls (hundreds of
// iterations without converging). Solving in y = L^T (q - q_initial) makes that part the
// identity, so L-BFGS only has to learn the few directions the active hinge and distance
// penalties add. Applying L^-1 / L^-T costs O(count) per evaluation.
class BandedCholesky {
 public:
  static constexpr int kBand = 3;
  explicit BandedCholesky(int n) : n_(n), l_(static_cast<size_t>(n) * (kBand + 1), 0.0) {}
  // Symmetric entry (r, c), |r - c| <= kBand, r >= c, before factorising.
  double& at(int r, int c) { return l_[static_cast<size_t>(r) * (kBand + 1) + static_cast<size_t>(r - c)]; }
  double at(int r, int c) const { return l_[static_cast<size_t>(r) * (kBand + 1) + static_cast<size_t>(r - c)]; }
  bool factorize() {
    for (int j = 0; j < n_; ++j) {
      double d = at(j, j);
      for (int k = std::max(0, j - kBand); k < j; ++k) d -= at(j, k) * at(j, k);
      if (!(d > 0.0)) return false;
      at(j, j) = std::sqrt(d);
      for (int i = j + 1; i <= std::min(n_ - 1, j + kBand); ++i) {
        double v = at(i, j);
        for (int k = std::max(0, i - kBand); k < j; ++k) v -= at(i, k) * at(j, k);
        at(i, j) = v / at(j, j);
      }
    }
    return true;
  }
  // x <- L^-1 x (forward) and x <- L^-T x (backward), on column d of a row-major n x 3 array.
  void solve_l(double* x, int d) const {
    for (int i = 0; i < n_; ++i) {
      double v = x[3 * i + d];
      for (int k = std::max(0, i - kBand); k < i; ++k) v -= at(i, k) * x[3 * k + d];
      x[3 * i + d] = v / at(i, i);
    }
  }
  void solve_lt(double* x, int d) const {
    for (int i = n_ - 1; i >= 0; --i) {
      double v = x[3 * i + d];
      for (int k = i + 1; k <= std::min(n_ - 1, i + kBand); ++k) v -= at(k, i) * x[3 * k + d];
      x[3 * i + d] = v / at(i, i);
    }
  }

 private:
  int n_;
  std::vector<double> l_;
};

// Hessian of the jerk term (and soft end cost) restricted to rows [first, first + count),
// factorised; a small ridge keeps it definite when the jerk weight is zero.
BandedCholesky quadratic_preconditioner(int n_points, double ts, const BsplineOptimizerOptions& o, int first, int count) {
  BandedCholesky h(count);
  const double c[4] = {-1.0, 3.0, -3.0, 1.0};
  const double wj = 2.0 * o.weights.jerk * ts / std::pow(ts, 6);
  for (int i = 0; i + 3 < n_points; ++i)
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b <= a; ++b) {
        const int r = i + a - first, col = i + b - first;
        if (r < 0 || r >= count || col < 0) continue;
        h.at(r, col) += wj * c[a] * c[b];
      }
  if (o.end_mode == BsplineOptimizerOptions::EndMode::soft_position) {
    const double e[3] = {1.0 / 6, 4.0 / 6, 1.0 / 6};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b <= a; ++b) {
        const int r = n_points - 3 + a - first, col = n_points - 3 + b - first;
        if (r >= 0 && r < count && col >= 0) h.at(r, col) += 2.0 * o.weights.end_position * e[a] * e[b];
      }
  }
  double trace = 0.0;
  for (int r = 0; r < count; ++r) trace += h.at(r, r);
  const double ridge = trace > 0.0 ? 1e-9 * trace / count : 1.0;
  for (int r = 0; r < count; ++r) h.at(r, r) += ridge;
  if (!h.factorize()) {  // cannot happen for a positive semi-definite sum plus a ridge; be safe
    h = BandedCholesky(count);
    for (int r = 0; r < count; ++r) h.at(r, r) = 1.0;
    h.factorize();
  }
  return h;
}

// The free control points [first, first + count) as Ceres parameters y = L^T (q - q_initial),
// x, y, z per point (see BandedCholesky).
class SplineCost final : public ceres::FirstOrderFunction {
 public:
  SplineCost(const Eigen::MatrixX3d& q, double ts, const DistanceQuery& distance, const BsplineOptimizerOptions& o,
             const Eigen::Vector3d& end_target, int first, int count, const BandedCholesky& l)
      : q_(q), q_initial_(q), ts_(ts), distance_(distance), o_(o), basis_(o.samples_per_interval, ts),
        end_target_(end_target), first_(first), count_(count), l_(l), work_(3 * static_cast<size_t>(count)) {}

  // q for parameters y.
  void control_points(const double* y, Eigen::MatrixX3d& q) const {
    std::copy(y, y + work_.size(), work_.begin());
    for (int d = 0; d < 3; ++d) l_.solve_lt(work_.data(), d);
    for (int r = 0; r < count_; ++r)
      for (int d = 0; d < 3; ++d) q(first_ + r, d) = q_initial_(first_ + r, d) + work_[3 * static_cast<size_t>(r) + static_cast<size_t>(d)];
  }

  bool Evaluate(const double* y, double* cost, double* gradient) const override {
    control_points(y, q_);
    const BsplineCostTerms c = evaluate(q_, ts_, distance_, o_, basis_, end_target_, gradient ? &grad_ : nullptr);
    *cost = c.total();
    if (gradient) {
      // dJ/dy = L^-1 dJ/dq.
      for (int r = 0; r < count_; ++r)
        for (int d = 0; d < 3; ++d) gradient[3 * r + d] = grad_(first_ + r, d);
      for (int d = 0; d < 3; ++d) l_.solve_l(gradient, d);
    }
    return std::isfinite(*cost);
  }
  int NumParameters() const override { return 3 * count_; }

 private:
  // Work buffers (Ceres evaluates from one thread): the fixed rows never change.
  mutable Eigen::MatrixX3d q_;
  mutable Eigen::MatrixX3d grad_;
  Eigen::MatrixX3d q_initial_;
  double ts_;
  const DistanceQuery& distance_;
  const BsplineOptimizerOptions& o_;
  SampleBasis basis_;
  Eigen::Vector3d end_target_;
  int first_, count_;
  const BandedCholesky& l_;
  mutable std::vector<double> work_;
};

}  // namespace

BsplineCostTerms bspline_cost(const Eigen::MatrixX3d& control_points, double interval, const DistanceQuery& distance,
                              const BsplineOptimizerOptions& options, const Eigen::Vector3d& end_target,
                              Eigen::MatrixX3d* gradient) {
  validate(options);
  // Validates rows and interval.
  const UniformBspline check(control_points, interval);
  (void)check;
  return evaluate(control_points, interval, distance, options, SampleBasis(options.samples_per_interval, interval),
                  end_target, gradient);
}

BsplineOptimizerReport optimize_bspline(UniformBspline& spline, const DistanceQuery& distance,
                                        const BsplineOptimizerOptions& options) {
  validate(options);
  if (spline.empty()) throw Error("optimize_bspline: empty spline");
  const Eigen::MatrixX3d& q0 = spline.control_points();
  const double ts = spline.interval();
  const int N = static_cast<int>(q0.rows());
  const bool fixed_end = options.end_mode == BsplineOptimizerOptions::EndMode::fixed_state;
  const int first = 3, count = N - 3 - (fixed_end ? 3 : 0);
  const Eigen::Vector3d end_target = spline.end_state().position;

  BsplineOptimizerReport report;
  const SampleBasis basis(options.samples_per_interval, ts);
  report.initial = evaluate(q0, ts, distance, options, basis, end_target, nullptr);
  report.initial_cost = report.initial.total();
  report.final = report.initial;
  report.final_cost = report.initial_cost;
  if (count <= 0 || options.max_iterations == 0) {
    report.converged = count <= 0;
    return report;
  }
  report.free_points = count;

  std::vector<double> x(3 * static_cast<size_t>(count), 0.0);  // y = 0: the input spline
  const BandedCholesky l = quadratic_preconditioner(N, ts, options, first, count);
  auto* cost = new SplineCost(q0, ts, distance, options, end_target, first, count, l);
  ceres::GradientProblem problem(cost);  // takes ownership
  ceres::GradientProblemSolver::Options so;
  so.line_search_direction_type = ceres::LBFGS;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.max_solver_time_in_seconds = options.max_solver_time > 0.0 ? options.max_solver_time : 1e9;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::GradientProblemSolver::Summary summary;
  const auto t0 = std::chrono::steady_clock::now();
  {
    // Ceres' line search logs a glog WARNING whenever its interpolating polynomial degenerates
    // (flat cost along the step, common near convergence): harmless, but thousands per episode
    // would bury every other message. Only errors are let through while it runs (worker
    // processes are single-threaded around this call, so the global flag is safe to swap).
    const int level = FLAGS_minloglevel;
    FLAGS_minloglevel = google::GLOG_ERROR;
    ceres::Solve(so, problem, x.data(), &summary);
    FLAGS_minloglevel = level;
  }
  report.solver_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  report.iterations = static_cast<int>(summary.iterations.size());
  report.converged = summary.termination_type == ceres::CONVERGENCE;

  Eigen::MatrixX3d q = q0;
  cost->control_points(x.data(), q);
  const BsplineCostTerms final_terms = evaluate(q, ts, distance, options, basis, end_target, nullptr);
  // Keep the input if the solver failed to improve it (e.g. a non-finite distance value).
  if (q.allFinite() && std::isfinite(final_terms.total()) && final_terms.total() <= report.initial_cost) {
    spline = UniformBspline(std::move(q), ts);
    report.final = final_terms;
    report.final_cost = final_terms.total();
  } else {
    report.converged = false;
  }
  return report;
}

}  // namespace qnav

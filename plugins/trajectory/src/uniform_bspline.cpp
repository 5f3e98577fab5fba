// Uniform cubic B-splines (Sec. V.B, Eq. 5 of "Flying to Image-Specified Objects: 3D Quadrotor
// Navigation via Cross-Graph Memory and Viewpoint Planning"; the representation FUEL uses).
// On segment i with local parameter s = t / ts - i in [0, 1],
//   p(s) = [1 s s^2 s^3] M [q_i q_i+1 q_i+2 q_i+3]^T,
//   M = 1/6 [[1 4 1 0], [-3 0 3 0], [3 -6 3 0], [-1 3 -3 1]],
// and each time derivative brings a factor 1 / ts.
#include "qnav/trajectory/uniform_bspline.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "qnav/error.hpp"

namespace qnav {

namespace {

// Rows of the cubic basis matrix M (already divided by 6).
constexpr double kM[4][4] = {{1.0 / 6, 4.0 / 6, 1.0 / 6, 0.0},
                             {-3.0 / 6, 0.0, 3.0 / 6, 0.0},
                             {3.0 / 6, -6.0 / 6, 3.0 / 6, 0.0},
                             {-1.0 / 6, 3.0 / 6, -3.0 / 6, 1.0 / 6}};

// sum_m row[m] * q_{i+m}: the polynomial coefficient vector of one power of s on segment i.
Eigen::Vector3d combine(const Eigen::MatrixX3d& q, int i, const double (&row)[4]) {
  return row[0] * q.row(i).transpose() + row[1] * q.row(i + 1).transpose() + row[2] * q.row(i + 2).transpose() +
         row[3] * q.row(i + 3).transpose();
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

std::string vec_str(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return os.str();
}

void check_interval(double interval, const char* where) {
  if (!(interval > 0.0) || !std::isfinite(interval)) {
    std::ostringstream os;
    os << where << ": knot interval must be finite and > 0, got " << interval;
    throw Error(os.str());
  }
}

// Calls on_root for each root in [0, 1] of the cubic g(s) = c0 + c1 s + c2 s^2 + c3 s^3. The cubic is monotone
// between the roots of its derivative (a quadratic, solved in closed form), so each piece has
// at most one root, found by bisection to machine precision.
template <class G>
void cubic_roots_in_unit(const double c[4], G&& on_root) {
  auto g = [&](double s) { return ((c[3] * s + c[2]) * s + c[1]) * s + c[0]; };
  // g'(s) = 3 c3 s^2 + 2 c2 s + c1.
  double cuts[4];
  int n = 0;
  cuts[n++] = 0.0;
  const double a = 3.0 * c[3], b = 2.0 * c[2], cc = c[1];
  double r[2];
  int nr = 0;
  const double scale = std::abs(a) + std::abs(b) + std::abs(cc);
  if (std::abs(a) > 1e-14 * scale) {
    const double disc = b * b - 4.0 * a * cc;
    if (disc >= 0.0) {
      const double sq = std::sqrt(disc);
      // Numerically stable pair.
      const double qq = -0.5 * (b + (b >= 0 ? sq : -sq));
      if (qq != 0.0) {
        r[nr++] = qq / a;
        r[nr++] = cc / qq;
      } else {
        r[nr++] = 0.0;
      }
    }
  } else if (std::abs(b) > 1e-14 * scale) {
    r[nr++] = -cc / b;
  }
  if (nr == 2 && r[0] > r[1]) std::swap(r[0], r[1]);
  for (int k = 0; k < nr; ++k)
    if (r[k] > 0.0 && r[k] < 1.0) cuts[n++] = r[k];
  cuts[n++] = 1.0;
  for (int k = 0; k + 1 < n; ++k) {
    double lo = cuts[k], hi = cuts[k + 1];
    double glo = g(lo), ghi = g(hi);
    if (glo == 0.0) on_root(lo);
    if (ghi == 0.0) on_root(hi);
    if ((glo < 0.0) == (ghi < 0.0) || glo == 0.0 || ghi == 0.0) continue;
    for (int it = 0; it < 100 && hi - lo > 1e-15; ++it) {
      const double mid = 0.5 * (lo + hi);
      const double gm = g(mid);
      if ((gm < 0.0) == (glo < 0.0)) {
        lo = mid;
        glo = gm;
      } else {
        hi = mid;
      }
    }
    on_root(0.5 * (lo + hi));
  }
}

}  // namespace

UniformBspline::UniformBspline(Eigen::MatrixX3d control_points, double interval) : q_(std::move(control_points)), ts_(interval) {
  if (q_.rows() < 4) {
    std::ostringstream os;
    os << "UniformBspline: a cubic B-spline needs at least 4 control points, got " << q_.rows();
    throw Error(os.str());
  }
  check_interval(interval, "UniformBspline");
  if (!q_.allFinite()) {
    for (Eigen::Index i = 0; i < q_.rows(); ++i)
      if (!q_.row(i).allFinite()) {
        std::ostringstream os;
        os << "UniformBspline: control point " << i << " is not finite: " << vec_str(q_.row(i).transpose());
        throw Error(os.str());
      }
  }
}

Eigen::Matrix3d UniformBspline::boundary_control_points(const BoundaryState& state, double interval) {
  check_interval(interval, "UniformBspline::boundary_control_points");
  const double ts = interval, ts2 = interval * interval;
  const Eigen::Vector3d& p = state.position;
  const Eigen::Vector3d& v = state.velocity;
  const Eigen::Vector3d& a = state.acceleration;
  // Inverse of p = (q0 + 4 q1 + q2) / 6, v = (q2 - q0) / (2 ts), a = (q0 - 2 q1 + q2) / ts^2.
  Eigen::Matrix3d rows;
  rows.row(0) = (p - ts * v + a * (ts2 / 3.0)).transpose();
  rows.row(1) = (p - a * (ts2 / 6.0)).transpose();
  rows.row(2) = (p + ts * v + a * (ts2 / 3.0)).transpose();
  return rows;
}

UniformBspline UniformBspline::fit(const std::vector<Eigen::Vector3d>& points_in, double interval,
                                   const Eigen::Vector3d& start_v, const Eigen::Vector3d& start_a,
                                   const Eigen::Vector3d& end_v, const Eigen::Vector3d& end_a) {
  if (points_in.size() < 2) {
    std::ostringstream os;
    os << "UniformBspline::fit: needs at least 2 points, got " << points_in.size();
    throw Error(os.str());
  }
  check_interval(interval, "UniformBspline::fit");
  for (size_t k = 0; k < points_in.size(); ++k)
    if (!finite(points_in[k])) {
      std::ostringstream os;
      os << "UniformBspline::fit: point " << k << " is not finite: " << vec_str(points_in[k]);
      throw Error(os.str());
    }
  const std::pair<const char*, const Eigen::Vector3d*> bounds[] = {
      {"start_v", &start_v}, {"start_a", &start_a}, {"end_v", &end_v}, {"end_a", &end_a}};
  for (const auto& [name, v] : bounds)
    if (!finite(*v)) throw Error(std::string("UniformBspline::fit: ") + name + " is not finite: " + vec_str(*v));

  // Six boundary conditions need six control points, i.e. at least 4 samples: subdivide
  // linearly otherwise (the duration, and so the meaning of the samples, is unchanged).
  std::vector<Eigen::Vector3d> sub;
  const std::vector<Eigen::Vector3d>* pts = &points_in;
  double ts = interval;
  if (points_in.size() < 4) {
    const int m = points_in.size() == 2 ? 3 : 2;
    for (size_t k = 0; k + 1 < points_in.size(); ++k)
      for (int j = 0; j < m; ++j) sub.push_back(points_in[k] + (points_in[k + 1] - points_in[k]) * (double(j) / m));
    sub.push_back(points_in.back());
    pts = &sub;
    ts = interval / m;
  }
  const std::vector<Eigen::Vector3d>& p = *pts;
  const int K = static_cast<int>(p.size());
  const int N = K + 2;
  Eigen::MatrixX3d q(N, 3);
  q.topRows<3>() = boundary_control_points({p.front(), start_v, start_a}, ts);
  q.bottomRows<3>() = boundary_control_points({p.back(), end_v, end_a}, ts);

  // Interior control points 3 .. N-4 by least squares on the interior knot positions
  // (q_k + 4 q_k+1 + q_k+2) / 6 = p_k, k = 1 .. K-2, the fixed ones moved to the right side.
  const int F = K - 4;
  if (F > 0) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(K - 2, F);
    Eigen::MatrixXd B(K - 2, 3);
    const double w[3] = {1.0 / 6, 4.0 / 6, 1.0 / 6};
    for (int k = 1; k <= K - 2; ++k) {
      Eigen::RowVector3d rhs = p[k].transpose();
      for (int m = 0; m < 3; ++m) {
        const int idx = k + m;  // control point index
        if (idx >= 3 && idx <= N - 4) A(k - 1, idx - 3) = w[m];
        else rhs -= w[m] * q.row(idx);
      }
      B.row(k - 1) = rhs;
    }
    q.middleRows(3, F) = A.householderQr().solve(B);
  }
  return UniformBspline(std::move(q), ts);
}

double UniformBspline::duration() const { return empty() ? 0.0 : num_segments() * ts_; }

int UniformBspline::locate(double t, double& s) const {
  if (empty()) throw Error("UniformBspline: evaluating an empty spline");
  const int n = num_segments();
  const double u = std::clamp(t, 0.0, duration()) / ts_;
  int i = static_cast<int>(std::floor(u));
  i = std::clamp(i, 0, n - 1);
  s = std::clamp(u - i, 0.0, 1.0);
  return i;
}

Eigen::Vector3d UniformBspline::position(double t) const {
  double s;
  const int i = locate(t, s);
  const double b[4] = {1.0, s, s * s, s * s * s};
  double w[4];
  for (int m = 0; m < 4; ++m) w[m] = b[0] * kM[0][m] + b[1] * kM[1][m] + b[2] * kM[2][m] + b[3] * kM[3][m];
  return combine(q_, i, w);
}

Eigen::Vector3d UniformBspline::velocity(double t) const {
  double s;
  const int i = locate(t, s);
  const double b[3] = {1.0, 2.0 * s, 3.0 * s * s};
  double w[4];
  for (int m = 0; m < 4; ++m) w[m] = (b[0] * kM[1][m] + b[1] * kM[2][m] + b[2] * kM[3][m]) / ts_;
  return combine(q_, i, w);
}

Eigen::Vector3d UniformBspline::acceleration(double t) const {
  double s;
  const int i = locate(t, s);
  double w[4];
  for (int m = 0; m < 4; ++m) w[m] = (2.0 * kM[2][m] + 6.0 * s * kM[3][m]) / (ts_ * ts_);
  return combine(q_, i, w);
}

Eigen::Vector3d UniformBspline::jerk(double t) const {
  double s;
  const int i = locate(t, s);
  double w[4];
  for (int m = 0; m < 4; ++m) w[m] = 6.0 * kM[3][m] / (ts_ * ts_ * ts_);
  return combine(q_, i, w);
}

BoundaryState UniformBspline::start_state() const { return {position(0.0), velocity(0.0), acceleration(0.0)}; }

BoundaryState UniformBspline::end_state() const {
  const double T = duration();
  return {position(T), velocity(T), acceleration(T)};
}

Eigen::MatrixX3d UniformBspline::velocity_points() const {
  if (empty()) return {};
  return (q_.bottomRows(q_.rows() - 1) - q_.topRows(q_.rows() - 1)) / ts_;
}

Eigen::MatrixX3d UniformBspline::acceleration_points() const {
  if (empty()) return {};
  const Eigen::MatrixX3d v = velocity_points();
  return (v.bottomRows(v.rows() - 1) - v.topRows(v.rows() - 1)) / ts_;
}

double UniformBspline::velocity_hull_bound() const {
  return empty() ? 0.0 : velocity_points().rowwise().norm().maxCoeff();
}

double UniformBspline::acceleration_hull_bound() const {
  return empty() ? 0.0 : acceleration_points().rowwise().norm().maxCoeff();
}

double UniformBspline::max_speed_on_segment(int i) const {
  if (i < 0 || i >= num_segments()) {
    std::ostringstream os;
    os << "UniformBspline::max_speed_on_segment: segment " << i << " outside 0.." << num_segments() - 1;
    throw Error(os.str());
  }
  // v(s) = A + B s + C s^2.
  double wa[4], wb[4], wc[4];
  for (int m = 0; m < 4; ++m) {
    wa[m] = kM[1][m] / ts_;
    wb[m] = 2.0 * kM[2][m] / ts_;
    wc[m] = 3.0 * kM[3][m] / ts_;
  }
  const Eigen::Vector3d A = combine(q_, i, wa), B = combine(q_, i, wb), C = combine(q_, i, wc);
  auto speed2 = [&](double s) { return (A + s * (B + s * C)).squaredNorm(); };
  // d/ds |v|^2 / 2 = (A + B s + C s^2) . (B + 2 C s).
  const double c[4] = {A.dot(B), 2.0 * A.dot(C) + B.dot(B), 3.0 * B.dot(C), 2.0 * C.dot(C)};
  double best = std::max(speed2(0.0), speed2(1.0));
  cubic_roots_in_unit(c, [&](double s) { best = std::max(best, speed2(s)); });
  return std::sqrt(best);
}

double UniformBspline::max_speed() const {
  double best = 0.0;
  for (int i = 0; i < num_segments(); ++i) best = std::max(best, max_speed_on_segment(i));
  return best;
}

double UniformBspline::max_acceleration() const { return acceleration_hull_bound(); }

}  // namespace qnav

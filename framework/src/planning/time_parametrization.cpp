#include "qnav/planning/time_parametrization.hpp"

#include <algorithm>
#include <cmath>

namespace qnav {

namespace {
double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }
}

Trajectory time_parametrize(const std::vector<Eigen::Vector3d>& path, double yaw0, double yaw1,
                            const TimeParametrizationOptions& o) {
  Trajectory traj;
  if (path.empty()) return traj;
  // Resample the polyline evenly and note the turning angle at each original vertex.
  std::vector<Eigen::Vector3d> pts{path.front()};
  std::vector<double> limit{0.0};
  auto step_of = [&](size_t i) {  // the resampled step length of segment i -> i + 1 of `path`
    const double len = (path[i + 1] - path[i]).norm();
    return len / std::max(1, static_cast<int>(std::ceil(len / o.sample_spacing)));
  };
  for (size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector3d a = path[i - 1], b = path[i];
    const double len = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / o.sample_spacing)));
    for (int k = 1; k <= n; ++k) {
      pts.push_back(a + (b - a) * (static_cast<double>(k) / n));
      limit.push_back(o.v_max);
    }
    if (i + 1 < path.size()) {
      const Eigen::Vector3d d0 = (b - a).normalized(), d1 = (path[i + 1] - b).normalized();
      const double turn = std::acos(std::clamp(d0.dot(d1), -1.0, 1.0));  // 0 = straight
      double v_turn = turn < 1e-3 ? o.v_max : std::min(o.v_max, o.corner_speed * (M_PI / 2) / turn);
      if (o.limit_corner_acceleration && turn >= 1e-3) {
        // The velocity turns between the sample before the vertex and the vertex: at speeds up
        // to v there, |dv| <= 2 v sin(turn / 2) in at least ds / v seconds. Half of a_max for
        // the turn; the passes below leave the other half to the change of speed.
        const double ds = std::min(step_of(i - 1), step_of(i));
        v_turn = std::min(v_turn, std::sqrt(0.5 * o.a_max * ds / (2.0 * std::sin(0.5 * turn))));
        limit[limit.size() - 2] = std::min(limit[limit.size() - 2], v_turn);
      }
      limit.back() = std::min(limit.back(), v_turn);
    }
  }
  limit.back() = 0.0;
  // v^2 <= v_prev^2 + 2 a ds, forwards then backwards.
  const double a_track = o.limit_corner_acceleration ? 0.5 * o.a_max : o.a_max;
  std::vector<double> v(limit);
  for (size_t i = 1; i < pts.size(); ++i)
    v[i] = std::min(v[i], std::sqrt(v[i - 1] * v[i - 1] + 2 * a_track * (pts[i] - pts[i - 1]).norm()));
  for (size_t i = pts.size() - 1; i-- > 0;)
    v[i] = std::min(v[i], std::sqrt(v[i + 1] * v[i + 1] + 2 * a_track * (pts[i + 1] - pts[i]).norm()));
  std::vector<double> t(pts.size(), 0.0);
  for (size_t i = 1; i < pts.size(); ++i) {
    const double ds = (pts[i] - pts[i - 1]).norm();
    const double vm = 0.5 * (v[i] + v[i - 1]);
    t[i] = t[i - 1] + (vm > 1e-6 ? ds / vm : (ds > 0 ? std::sqrt(2 * ds / a_track) : 0.0));
  }
  const double dyaw = wrap(yaw1 - yaw0);
  const double T = std::max(t.back(), std::abs(dyaw) / o.yaw_rate_max);
  for (size_t i = 0; i < pts.size(); ++i) {
    TrajectorySample s;
    s.t = t[i];
    s.position = pts[i];
    if (i + 1 < pts.size()) {
      const Eigen::Vector3d d = pts[i + 1] - pts[i];
      s.velocity = d.norm() > 1e-9 ? Eigen::Vector3d(d.normalized() * v[i]) : Eigen::Vector3d::Zero();
    }
    s.yaw = wrap(yaw0 + dyaw * (T > 0 ? s.t / T : 1.0));
    s.yaw_rate = T > 0 ? dyaw / T : 0.0;
    traj.samples.push_back(s);
  }
  if (T > t.back() + 1e-9) {  // hold the position while the yaw finishes turning
    TrajectorySample s = traj.samples.back();
    s.t = T;
    s.velocity.setZero();
    s.yaw = wrap(yaw1);
    traj.samples.push_back(s);
  }
  // Feed-forward acceleration, consistent with the sampled velocities, so a tracking
  // controller follows without lag or overshoot.
  auto& ss = traj.samples;
  for (size_t i = 0; i + 1 < ss.size(); ++i) {
    const double dt = ss[i + 1].t - ss[i].t;
    if (dt > 1e-9) ss[i].acceleration = (ss[i + 1].velocity - ss[i].velocity) / dt;
  }
  ss.back().yaw_rate = 0.0;
  return traj;
}

}  // namespace qnav

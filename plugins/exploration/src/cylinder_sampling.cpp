#include "qnav/exploration/cylinder_sampling.hpp"

#include <algorithm>
#include <cmath>

namespace qnav::exploration {

std::vector<Eigen::Vector3d> cylinder_samples(const Eigen::Vector3d& c, const CylinderSampling& s) {
  std::vector<Eigen::Vector3d> out;
  const double step = std::max(s.spacing, 0.05);
  const int heights = static_cast<int>(std::floor(s.height_span / step + 1e-9));
  for (double r = s.r_min; r <= s.r_max + 1e-9; r += step) {
    // Samples `spacing` apart along the ring (at least four per ring); a ring of radius 0 is
    // the axis itself, one sample per height.
    const int n = r <= 1e-9 ? 1 : std::max(4, static_cast<int>(std::round(2 * M_PI * r / step)));
    for (int h = -heights; h <= heights; ++h)
      for (int i = 0; i < n; ++i) {
        const double a = 2 * M_PI * i / n;
        out.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a), c.z() + h * step);
      }
  }
  return out;
}

std::vector<Eigen::Vector3d> footprint_ring_samples(const Eigen::AlignedBox3d& box, const CylinderSampling& s) {
  std::vector<Eigen::Vector3d> out;
  if (box.isEmpty()) return out;
  const double step = std::max(s.spacing, 0.05);
  const int heights = static_cast<int>(std::floor(s.height_span / step + 1e-9));
  const Eigen::Vector3d c = box.center();
  const double w = box.sizes().x(), h = box.sizes().y();
  for (double r = s.r_min; r <= s.r_max + 1e-9; r += step) {
    // The perimeter walked from the middle of the +x side, counter-clockwise: four straight
    // sides (h, w, h, w long) joined by quarter circles of radius r about the corners.
    const double arc = 0.5 * M_PI * r, perimeter = 2 * (w + h) + 4 * arc;
    const int n = std::max(4, static_cast<int>(std::round(perimeter / step)));
    for (int i = 0; i < n; ++i) {
      double t = perimeter * i / n;
      // Side k goes from corner k-1 to corner k; corners at (±w/2, ±h/2) in turn.
      const double sides[4] = {h, w, h, w};
      const Eigen::Vector2d normals[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
      const Eigen::Vector2d starts[4] = {{0.5 * w, -0.5 * h}, {0.5 * w, 0.5 * h}, {-0.5 * w, 0.5 * h}, {-0.5 * w, -0.5 * h}};
      t += 0.5 * h;  // start at the middle of side 0
      Eigen::Vector2d q = Eigen::Vector2d::Zero();
      for (int k = 0;; k = (k + 1) % 4) {
        if (t <= sides[k]) {
          const Eigen::Vector2d dir(-normals[k].y(), normals[k].x());
          q = starts[k] + dir * t + normals[k] * r;
          break;
        }
        t -= sides[k];
        if (t <= arc) {
          const double a = std::atan2(normals[k].y(), normals[k].x()) + (r > 0 ? t / r : 0.0);
          const Eigen::Vector2d corner = starts[k] + Eigen::Vector2d(-normals[k].y(), normals[k].x()) * sides[k];
          q = corner + r * Eigen::Vector2d(std::cos(a), std::sin(a));
          break;
        }
        t -= arc;
      }
      for (int z = -heights; z <= heights; ++z) out.emplace_back(c.x() + q.x(), c.y() + q.y(), c.z() + z * step);
    }
  }
  return out;
}

std::vector<double> yaw_candidates(double first, double step) {
  std::vector<double> out;
  const int n = std::max(1, static_cast<int>(std::round(2 * M_PI / std::max(step, 1e-3))));
  for (int i = 0; i < n; ++i) out.push_back(std::remainder(first + i * 2 * M_PI / n, 2 * M_PI));
  return out;
}

double yaw_change(double from, double to) { return std::abs(std::remainder(to - from, 2 * M_PI)); }

}  // namespace qnav::exploration

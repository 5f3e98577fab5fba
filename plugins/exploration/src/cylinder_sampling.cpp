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

std::vector<double> yaw_candidates(double first, double step) {
  std::vector<double> out;
  const int n = std::max(1, static_cast<int>(std::round(2 * M_PI / std::max(step, 1e-3))));
  for (int i = 0; i < n; ++i) out.push_back(std::remainder(first + i * 2 * M_PI / n, 2 * M_PI));
  return out;
}

double yaw_change(double from, double to) { return std::abs(std::remainder(to - from, 2 * M_PI)); }

}  // namespace qnav::exploration

#include "qnav/exploration/visibility.hpp"

#include <algorithm>
#include <cmath>

#include "qnav/mapping/voxel_traversal.hpp"

namespace qnav::exploration {

bool Frustum::contains(const Eigen::Vector3d& d, double yaw) const { return contains(d, std::cos(yaw), std::sin(yaw)); }

bool Frustum::contains(const Eigen::Vector3d& d, double c, double s) const {
  const double r2 = d.squaredNorm();
  if (!(r2 > 0) || r2 > range * range) return false;
  // Camera frame: x forward, y left, z up.
  const double x = c * d.x() + s * d.y(), y = -s * d.x() + c * d.y();
  if (x <= 0) return false;
  // tan(45°) is the common case; the general one costs two tangents.
  const double th = hfov == M_PI / 2 ? 1.0 : std::tan(0.5 * hfov), tv = vfov == M_PI / 2 ? 1.0 : std::tan(0.5 * vfov);
  return std::abs(y) <= x * th && std::abs(d.z()) <= x * tv;
}

InformationGain::InformationGain(const Frustum& frustum, double ray_step)
    : frustum_(frustum), ray_step_(std::max(ray_step, 1e-3)) {
  const double step = std::max(ray_step, 1e-3);
  const int n_az = std::max(4, static_cast<int>(std::round(2 * M_PI / step)));
  const int n_el = std::max(1, static_cast<int>(std::floor(frustum.vfov / step)) + 1);
  for (int e = 0; e < n_el; ++e) {
    const double el = n_el == 1 ? 0.0 : -0.5 * frustum.vfov + e * frustum.vfov / (n_el - 1);
    for (int a = 0; a < n_az; ++a) {
      const double az = a * 2 * M_PI / n_az;
      dirs_.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    }
  }
  counts_.resize(dirs_.size());
}

std::vector<int> InformationGain::evaluate(const OccupancyMap& map, const Eigen::Vector3d& position,
                                           const std::vector<double>& yaws) {
  return cast(map.resolution(), position, yaws, [&](const Eigen::Vector3i& k) { return map.voxel_state(k); });
}

int InformationGain::unknown_world_gain(double resolution) {
  // Any position: a voxel centre nudged off the symmetric case, as viewpoints sit on the lattice.
  const Eigen::Vector3d p = Eigen::Vector3d::Constant(0.5 * resolution);
  return cast(resolution, p, {0.0}, [](const Eigen::Vector3i&) { return VoxelState::unknown; }).front();
}

template <class StateOf>
std::vector<int> InformationGain::cast(double res, const Eigen::Vector3d& position, const std::vector<double>& yaws,
                                       const StateOf& state_of) {
  // Rays share voxels only near the position (at the ray spacing they are a voxel apart from
  // about res / ray_step metres on): voxels are deduplicated inside that cube and counted
  // once per ray beyond it, which keeps the stamp cube small enough to stay in cache.
  const int half = static_cast<int>(std::ceil(std::min(frustum_.range, 1.5 * res / ray_step_) / res)) + 1;
  if (side_ != 2 * half + 1) {
    side_ = 2 * half + 1;
    stamp_.assign(static_cast<size_t>(side_) * side_ * side_, 0u);
    tag_ = 0;
  }
  if (++tag_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    tag_ = 1;
  }
  const Eigen::Vector3i c0 = voxel_key(position, res) - Eigen::Vector3i::Constant(half);
  // Only rays inside some requested frustum are cast.
  std::vector<std::pair<double, double>> cs;
  for (double y : yaws) cs.emplace_back(std::cos(y), std::sin(y));
  for (size_t r = 0; r < dirs_.size(); ++r) {
    counts_[r] = 0;
    bool wanted = false;
    for (const auto& [c, s] : cs) wanted |= frustum_.contains(dirs_[r] * (0.5 * frustum_.range), c, s);
    if (!wanted) continue;
    int count = 0;
    traverse_voxels(position, position + dirs_[r] * frustum_.range, res, true, [&](const Eigen::Vector3i& k) {
      const VoxelState s = state_of(k);
      if (s == VoxelState::occupied) return false;  // occluded from here on
      if (s == VoxelState::unknown) {
        const Eigen::Vector3i l = k - c0;
        if ((l.array() < 0).any() || (l.array() >= side_).any()) {
          ++count;
          return true;
        }
        std::uint32_t& st = stamp_[(static_cast<size_t>(l.z()) * side_ + l.y()) * side_ + l.x()];
        if (st != tag_) {
          st = tag_;
          ++count;
        }
      }
      return true;
    });
    counts_[r] = count;
  }
  std::vector<int> gains(yaws.size(), 0);
  for (size_t y = 0; y < yaws.size(); ++y) {
    const double c = std::cos(yaws[y]), s = std::sin(yaws[y]);
    for (size_t r = 0; r < dirs_.size(); ++r)
      if (counts_[r] && frustum_.contains(dirs_[r] * (0.5 * frustum_.range), c, s)) gains[y] += counts_[r];
  }
  return gains;
}

BoxCoverage::BoxCoverage(const Eigen::AlignedBox3d& box, double spacing) : box_(box) {
  const Eigen::Vector3d size = box.sizes();
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    const int nu = std::max(1, static_cast<int>(std::ceil(size[u] / spacing)));
    const int nv = std::max(1, static_cast<int>(std::ceil(size[v] / spacing)));
    const double cell_area = (size[u] / nu) * (size[v] / nv);
    for (int side = 0; side < 2; ++side) {
      Eigen::Vector3d normal = Eigen::Vector3d::Zero();
      normal[axis] = side ? 1.0 : -1.0;
      for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
          Eigen::Vector3d p;
          p[axis] = side ? box.max()[axis] : box.min()[axis];
          p[u] = box.min()[u] + (i + 0.5) * size[u] / nu;
          p[v] = box.min()[v] + (j + 0.5) * size[v] / nv;
          samples_.push_back({p, normal, cell_area});
          area_ += cell_area;
        }
    }
  }
}

bool line_of_sight(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b, bool unknown_occludes,
                   const Eigen::AlignedBox3d* ignore) {
  const double res = map.resolution();
  const Eigen::Vector3i first = voxel_key(a, res);
  return traverse_voxels(a, b, res, false, [&](const Eigen::Vector3i& k) {
    if (k == first) return true;  // the camera is there
    if (ignore && ignore->contains(voxel_center(k, res))) return true;
    const VoxelState s = map.voxel_state(k);
    return !(s == VoxelState::occupied || (unknown_occludes && s == VoxelState::unknown));
  });
}

double BoxCoverage::evaluate(const OccupancyMap& map, const Eigen::Vector3d& position, double yaw,
                             const Frustum& frustum, bool unknown_occludes) const {
  if (area_ <= 0) return 0.0;
  const double res = map.resolution();
  Eigen::AlignedBox3d own = box_;
  own.min().array() -= res;
  own.max().array() += res;
  double seen = 0.0;
  for (const auto& s : samples_) {
    const Eigen::Vector3d to_camera = position - s.point;
    if (s.normal.dot(to_camera) <= 0) continue;  // the face looks away
    if (!frustum.contains(-to_camera, yaw)) continue;
    // Step off the surface so the sample's own voxel does not hide it.
    if (!line_of_sight(map, position, s.point + s.normal * (0.5 * res), unknown_occludes, &own)) continue;
    seen += s.area;
  }
  return seen / area_;
}

}  // namespace qnav::exploration

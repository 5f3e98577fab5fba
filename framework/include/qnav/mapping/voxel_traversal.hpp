#pragma once
// Voxel traversal along a segment (Amanatides & Woo's 3D DDA) on the grid whose voxel k spans
// [k*res, (k+1)*res) in each axis: the grid of every occupancy map here (OctoMap keys are the
// same cells shifted by 2^15). Used to clear free space during integration, and for the
// occlusion-aware visibility of viewpoints (IG of Eq. 3, Cov of Eq. 4).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

namespace qnav {

inline Eigen::Vector3i voxel_key(const Eigen::Vector3d& p, double res) {
  return (p / res).array().floor().cast<int>();
}
inline Eigen::Vector3d voxel_center(const Eigen::Vector3i& k, double res) {
  return (k.cast<double>().array() + 0.5).matrix() * res;
}

// Where a ray from `origin` along unit `dir` enters voxel `k` (slab test; 0 if it starts inside).
inline double voxel_entry_distance(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, const Eigen::Vector3i& k,
                                   double res) {
  double t0 = 0.0;
  for (int i = 0; i < 3; ++i)
    if (dir[i] != 0) {
      const double a = (k[i] * res - origin[i]) / dir[i], b = ((k[i] + 1) * res - origin[i]) / dir[i];
      t0 = std::max(t0, std::min(a, b));
    }
  return t0;
}

// Visits the voxels the segment from `a` to `b` crosses, in order, starting with a's voxel.
// `visit(key)` returns false to stop. b's voxel is visited only when `include_end`.
// Returns false when a visit stopped the walk.
template <class Visit>
bool traverse_voxels(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double res, bool include_end, Visit&& visit) {
  Eigen::Vector3i k = voxel_key(a, res);
  const Eigen::Vector3i end = voxel_key(b, res);
  const Eigen::Vector3d d = b - a;
  int step[3];
  double t_max[3], t_delta[3];
  for (int i = 0; i < 3; ++i) {
    if (d[i] > 0) {
      step[i] = 1;
      t_delta[i] = res / d[i];
      t_max[i] = ((k[i] + 1) * res - a[i]) / d[i];
    } else if (d[i] < 0) {
      step[i] = -1;
      t_delta[i] = -res / d[i];
      t_max[i] = (k[i] * res - a[i]) / d[i];
    } else {
      step[i] = 0;
      t_delta[i] = t_max[i] = std::numeric_limits<double>::infinity();
    }
  }
  // A segment of n voxel crossings visits n+1 voxels; the bound guards against rounding.
  const int crossings = (end - k).cwiseAbs().sum();
  for (int n = 0; n <= crossings; ++n) {
    if (k == end) return include_end ? visit(static_cast<const Eigen::Vector3i&>(k)) : true;
    if (!visit(static_cast<const Eigen::Vector3i&>(k))) return false;
    const int axis = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
    k[axis] += step[axis];
    t_max[axis] += t_delta[axis];
  }
  return true;
}

}  // namespace qnav

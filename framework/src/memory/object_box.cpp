#include "qnav/memory/object_box.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace qnav {

ObjectBoxEstimate estimate_object_box(const Detection& det, const DepthImage& depth, const Pose& pose,
                                      const CameraModel& cam, const MemoryOptions& options) {
  ObjectBoxEstimate out;
  const int u0 = std::max(0, static_cast<int>(std::floor(det.x0)));
  const int v0 = std::max(0, static_cast<int>(std::floor(det.y0)));
  const int u1 = std::min(depth.width, static_cast<int>(std::ceil(det.x1)));
  const int v1 = std::min(depth.height, static_cast<int>(std::ceil(det.y1)));
  const bool use_mask = !det.mask.empty() && det.mask.width == depth.width && det.mask.height == depth.height;
  struct Pixel {
    int u, v;
    float z;
  };
  std::vector<Pixel> px;
  for (int v = v0; v < v1; ++v)
    for (int u = u0; u < u1; ++u) {
      if (use_mask && *det.mask.at(u, v) == 0) continue;
      const float z = *depth.at(u, v);
      if (!std::isfinite(z) || z <= cam.min_depth || z >= cam.max_depth) continue;
      px.push_back({u, v, z});
    }
  if (static_cast<int>(px.size()) < options.min_object_pixels) return out;
  std::vector<float> zs(px.size());
  for (size_t i = 0; i < px.size(); ++i) zs[i] = px[i].z;
  std::nth_element(zs.begin(), zs.begin() + zs.size() / 2, zs.end());
  const double median = zs[zs.size() / 2];
  out.median_depth = median;
  // Back-project the pixels of the dominant surface (camera looks along body x, y left, z up).
  const Eigen::Matrix3d R = pose.orientation.toRotationMatrix();
  std::vector<double> xs, ys, hs;
  for (const auto& p : px) {
    if (std::abs(p.z - median) > options.depth_band) continue;
    const Eigen::Vector3d body(p.z, -(p.u - cam.cx) / cam.fx * p.z, -(p.v - cam.cy) / cam.fy * p.z);
    const Eigen::Vector3d w = pose.position + R * body;
    xs.push_back(w.x());
    ys.push_back(w.y());
    hs.push_back(w.z());
  }
  out.pixels = static_cast<int>(xs.size());
  if (out.pixels < options.min_object_pixels) return out;
  auto range = [&](std::vector<double>& a, double& lo, double& hi) {
    std::sort(a.begin(), a.end());
    const size_t n = a.size();
    const size_t i0 = static_cast<size_t>(std::floor(options.box_percentile * (n - 1)));
    const size_t i1 = static_cast<size_t>(std::ceil((1.0 - options.box_percentile) * (n - 1)));
    lo = a[i0];
    hi = a[std::max(i0, i1)];
  };
  Eigen::Vector3d lo, hi;
  range(xs, lo.x(), hi.x());
  range(ys, lo.y(), hi.y());
  range(hs, lo.z(), hi.z());
  out.box = Eigen::AlignedBox3d(lo, hi);
  out.valid = true;
  return out;
}

}  // namespace qnav

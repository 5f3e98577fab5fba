#include "qnav/mapping/depth_endpoints.hpp"

#include <cmath>

namespace qnav {

namespace {
constexpr double kSurfaceNudge = 1e-4;  // metres
}  // namespace

void depth_endpoints(const DepthImage& depth, const Pose& pose, const CameraModel& cam, double max_range, int stride,
                     DepthEndpoints& out) {
  out.hits.clear();
  out.clears.clear();
  const Eigen::Matrix3d R = pose.orientation.toRotationMatrix();
  out.origin = pose.position;
  out.bounds = Eigen::AlignedBox3d(out.origin, out.origin);
  if (stride < 1) stride = 1;
  const bool same_camera = out.rays_stride == stride && out.rays_camera.width == cam.width &&
                           out.rays_camera.height == cam.height && out.rays_camera.fx == cam.fx &&
                           out.rays_camera.fy == cam.fy && out.rays_camera.cx == cam.cx && out.rays_camera.cy == cam.cy;
  if (!same_camera) {
    out.unit_rays.clear();
    out.ray_norms.clear();
    for (int v = 0; v < cam.height; v += stride)
      for (int u = 0; u < cam.width; u += stride) {
        // z-depth is measured along body x: the ray has unit forward component.
        const Eigen::Vector3d dir_b(1.0, -(u - cam.cx) / cam.fx, -(v - cam.cy) / cam.fy);
        out.ray_norms.push_back(dir_b.norm());
        out.unit_rays.push_back(dir_b / dir_b.norm());
      }
    out.rays_camera = cam;
    out.rays_stride = stride;
  }
  const int columns = (cam.width + stride - 1) / stride;
  for (int v = 0; v < depth.height && v < cam.height; v += stride)
    for (int u = 0; u < depth.width && u < cam.width; u += stride) {
      const float z = *depth.at(u, v);
      // NaN and -Inf are invalid (no information), 0 or below min_depth too near to measure.
      if (std::isnan(z) || z <= cam.min_depth) continue;
      const size_t i = static_cast<size_t>(v / stride) * columns + static_cast<size_t>(u / stride);
      const double norm = out.ray_norms[i];
      const bool hit = std::isfinite(z) && z * norm <= max_range;
      // A hit is moved 0.1 mm past the surface: a face lying exactly on a voxel boundary (walls
      // of built scenes often do) then always marks the voxel behind it, whatever the float or
      // double rounding of a backend's keys.
      const Eigen::Vector3d end = out.origin + R * out.unit_rays[i] * (hit ? z * norm + kSurfaceNudge : max_range);
      (hit ? out.hits : out.clears).push_back(end);
      out.bounds.extend(end);
    }
}

}  // namespace qnav

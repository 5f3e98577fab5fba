#pragma once
// The simulator's RGB-D camera: an Embree 3 ray caster over the scene mesh that renders
// textured, lit RGB (bilinear texture lookups, ambient + headlight + point lights), metric
// z-depth and per-pixel instance ids, and answers the geometric queries of collision checking
// (nearest-surface distance) and visibility (segment occlusion).
#include <memory>
#include <string>
#include <vector>

#include "qnav/sim/mesh.hpp"
#include "qnav/types/camera.hpp"
#include "qnav/types/image.hpp"
#include "qnav/types/pose.hpp"

namespace qnav::sim {

// How the renderer casts its rays (docs/evaluation_at_scale.md, "Ray packets"):
// - single: one rtcIntersect1 per pixel;
// - packets: 16 rays of a row at a time through Embree's packet kernel (rtcIntersect16), the
//   default; every pixel equal, bit for bit, to `single` on the benchmark's frames;
// - coherent: the same packets with Embree's coherent-ray hint (frustum traversal), faster
//   again, but Embree does not promise the same hit: on the benchmark's frames 0.015% of the
//   depth pixels differ (by up to 1.6%). Off by default: it changes what the agent observes.
enum class RayKernel { single, packets, coherent };
RayKernel ray_kernel_from_name(const std::string& name);  // throws qnav::Error on another name

struct RenderOptions {
  float ambient = 0.45f;          // light everywhere
  float headlight = 0.35f;        // a light at the camera, so no view is ever black
  float light_intensity = 0.55f;  // each point light, at distance 0
  float light_range = 4.0f;       // metres at which a point light falls to half
  int threads = 2;                // rows are split among this many threads (see render_threads_for)
  RayKernel rays = RayKernel::packets;
};

// The threads a renderer asked for `requested` uses: QNAV_RENDER_THREADS (1..64) instead when
// it is set, and never more than the CPUs this process may run on (its affinity mask). The
// image does not depend on it: each pixel is computed alike on whichever thread renders it.
int render_threads_for(int requested);

// The scene's point lights as the renderer adds them to a surface point's light: stored by
// coordinate, so that four lights are computed at once.
class PointLights {
 public:
  PointLights() = default;
  PointLights(const std::vector<Eigen::Vector3f>& lights, float intensity, float range);
  // `light` plus each light's diffuse term at surface point p with unit normal n, in the lights'
  // order: intensity * max(0, n . (l - p) / |l - p|) / (1 + (|l - p| / range)^2), lights
  // nearer than 1 mm skipped. The same float as the scalar Eigen loop, bit for bit.
  float add(float light, const Eigen::Vector3f& p, const Eigen::Vector3f& n) const;
  size_t size() const { return count_; }

 private:
  std::vector<float> x_, y_, z_;  // padded with zeros to a multiple of four
  size_t count_ = 0;
  float intensity_ = 0.0f, range_ = 1.0f;
};

class Renderer {
 public:
  Renderer(std::shared_ptr<const TriMesh> mesh, std::vector<Eigen::Vector3f> lights, RenderOptions options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Renders the camera at `pose` (the camera looks along body x, level with the body). Any of
  // the outputs may be null. Depth is z-depth in metres, +Inf where nothing is hit within
  // camera.max_depth and 0 where a surface is nearer than camera.min_depth; ids are instance
  // ids, -1 for structure and background.
  void render(const Pose& pose, const CameraModel& camera, ImageRGB* rgb, DepthImage* depth, InstanceImage* ids) const;
  // The threads the next frame of `rows` rows renders on: the construction's count
  // (render_threads_for), or more while a `qnav eval` parent has given this worker a larger
  // share of the cores (qnav/evaluation/thread_share.hpp).
  int frame_threads(int rows) const;
  // Distance from `p` to the nearest surface, or `max_distance` if none is nearer.
  float distance(const Eigen::Vector3f& p, float max_distance) const;
  // Distance along the unit direction `dir` to the first surface, or +inf beyond `max_t`.
  float cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float max_t) const;
  // Whether the straight segment a-b crosses any surface (ignoring `end_slack` metres at b).
  bool occluded(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float end_slack = 0.0f) const;
  // Instance id of the triangle hit first along a ray, -1 for structure, -2 for nothing.
  int cast_instance(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float max_t) const;

  const TriMesh& mesh() const { return *mesh_; }

 private:
  struct Impl;
  std::shared_ptr<const TriMesh> mesh_;
  std::unique_ptr<Impl> impl_;
};

// Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3f closest_point_on_triangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                                          const Eigen::Vector3f& c);

}  // namespace qnav::sim

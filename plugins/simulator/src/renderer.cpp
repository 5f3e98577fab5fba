#include "qnav/sim/renderer.hpp"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>

#include "qnav/sim/parallel_ranges.hpp"
#include "qnav/error.hpp"

namespace qnav::sim {

Eigen::Vector3f closest_point_on_triangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                                          const Eigen::Vector3f& c) {
  const Eigen::Vector3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const float denom = 1.0f / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

struct Renderer::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<Eigen::Vector3f> lights;
  RenderOptions options;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

struct PointQueryData {
  const TriMesh* mesh;
};

bool point_query_callback(RTCPointQueryFunctionArguments* args) {
  const auto* data = static_cast<const PointQueryData*>(args->userPtr);
  const Eigen::Vector3i& t = data->mesh->triangles[args->primID];
  const Eigen::Vector3f p(args->query->x, args->query->y, args->query->z);
  const Eigen::Vector3f q = closest_point_on_triangle(p, data->mesh->positions[t[0]], data->mesh->positions[t[1]],
                                                      data->mesh->positions[t[2]]);
  const float d = (q - p).norm();
  if (d < args->query->radius) {
    args->query->radius = d;  // shrinks the search sphere: Embree skips farther nodes
    return true;
  }
  return false;
}

Eigen::Vector3f sample_texture(const Texture& tex, float u, float v) {
  // OBJ convention: v = 0 at the bottom row; textures are stored top row first.
  const float x = (u - std::floor(u)) * tex.width - 0.5f;
  const float y = (1.0f - (v - std::floor(v))) * tex.height - 0.5f;
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const float fx = x - x0, fy = y - y0;
  auto texel = [&](int xi, int yi) {
    xi = ((xi % tex.width) + tex.width) % tex.width;
    yi = ((yi % tex.height) + tex.height) % tex.height;
    const std::uint8_t* p = tex.rgb.data() + (static_cast<size_t>(yi) * tex.width + xi) * 3;
    return Eigen::Vector3f(p[0] / 255.0f, p[1] / 255.0f, p[2] / 255.0f);
  };
  const Eigen::Vector3f t00 = texel(x0, y0), t10 = texel(x0 + 1, y0), t01 = texel(x0, y0 + 1),
                        t11 = texel(x0 + 1, y0 + 1);
  Eigen::Vector3f out;
  for (int k = 0; k < 3; ++k)
    out[k] = (1 - fy) * ((1 - fx) * t00[k] + fx * t10[k]) + fy * ((1 - fx) * t01[k] + fx * t11[k]);
  return out;
}

void init_ray(RTCRayHit& rh, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tmax) {
  rh.ray.org_x = o.x();
  rh.ray.org_y = o.y();
  rh.ray.org_z = o.z();
  rh.ray.dir_x = d.x();
  rh.ray.dir_y = d.y();
  rh.ray.dir_z = d.z();
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = tmax;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

}  // namespace

Renderer::Renderer(std::shared_ptr<const TriMesh> mesh, std::vector<Eigen::Vector3f> lights, RenderOptions options)
    : mesh_(std::move(mesh)), impl_(std::make_unique<Impl>()) {
  if (!mesh_ || mesh_->triangles.empty()) throw Error("renderer: the scene mesh has no triangles");
  mesh_->validate("renderer scene");
  impl_->lights = std::move(lights);
  impl_->options = options;
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw Error("renderer: cannot create an Embree device");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* verts = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                            3 * sizeof(float), mesh_->positions.size()));
  for (size_t i = 0; i < mesh_->positions.size(); ++i)
    for (int k = 0; k < 3; ++k) verts[3 * i + k] = mesh_->positions[i][k];
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), mesh_->triangles.size()));
  for (size_t i = 0; i < mesh_->triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) idx[3 * i + k] = static_cast<unsigned>(mesh_->triangles[i][k]);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(impl_->scene);
}

Renderer::~Renderer() = default;

void Renderer::render(const Pose& pose, const CameraModel& cam, ImageRGB* rgb, DepthImage* depth,
                      InstanceImage* ids) const {
  if (rgb) *rgb = ImageRGB(cam.width, cam.height, 0);
  // No surface within max_depth: +Inf, the "no return in range" reading of ROS REP 117 (NaN
  // is kept for invalid pixels, which a real camera reports and the maps ignore).
  if (depth) *depth = DepthImage(cam.width, cam.height, std::numeric_limits<float>::infinity());
  if (ids) *ids = InstanceImage(cam.width, cam.height, -1);
  const Eigen::Matrix3f R = pose.orientation.toRotationMatrix().cast<float>();
  const Eigen::Vector3f origin = pose.position.cast<float>();
  const Eigen::Vector3f fwd = R.col(0), left = R.col(1), up = R.col(2);
  const TriMesh& mesh = *mesh_;
  const RenderOptions& opt = impl_->options;
  const float max_t = static_cast<float>(cam.max_depth), min_t = static_cast<float>(cam.min_depth);

  auto rows = [&](int v0, int v1) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    for (int v = v0; v < v1; ++v)
      for (int u = 0; u < cam.width; ++u) {
        // Optical axis = body x; image right = -body y; image down = -body z. The forward
        // component of the direction is 1, so the hit distance t is the z-depth itself.
        const float a = static_cast<float>((u - cam.cx) / cam.fx), b = static_cast<float>((v - cam.cy) / cam.fy);
        const Eigen::Vector3f dir = fwd - a * left - b * up;
        init_ray(rh, origin, dir, max_t);
        rtcIntersect1(impl_->scene, &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;  // no return: +Inf depth
        if (rh.ray.tfar < min_t) {
          if (depth) *depth->at(u, v) = 0.0f;  // a surface too near to measure (as RGB-D sensors report)
          continue;
        }
        const unsigned prim = rh.hit.primID;
        if (depth) *depth->at(u, v) = rh.ray.tfar;
        if (ids) *ids->at(u, v) = mesh.triangle_instance.empty() ? -1 : mesh.triangle_instance[prim];
        if (!rgb) continue;
        const Material& m = mesh.materials[mesh.triangle_material[prim]];
        Eigen::Vector3f albedo = m.diffuse;
        if (m.texture && m.texture->width > 0 && !mesh.uvs.empty()) {
          const Eigen::Vector3i& t = mesh.triangles[prim];
          const float bu = rh.hit.u, bv = rh.hit.v;
          const Eigen::Vector2f uv = (1 - bu - bv) * mesh.uvs[t[0]] + bu * mesh.uvs[t[1]] + bv * mesh.uvs[t[2]];
          albedo = albedo.cwiseProduct(sample_texture(*m.texture, uv.x(), uv.y())) * 1.25f;
        }
        Eigen::Vector3f n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
        n.normalize();
        const Eigen::Vector3f view = -dir.normalized();
        if (n.dot(view) < 0) n = -n;  // two-sided: models are not always closed or consistently wound
        const Eigen::Vector3f p = origin + rh.ray.tfar * dir;
        float light = opt.ambient + opt.headlight * n.dot(view);
        for (const auto& l : impl_->lights) {
          const Eigen::Vector3f to = l - p;
          const float dist = to.norm();
          if (dist < 1e-3f) continue;
          const float ndl = n.dot(to / dist);
          if (ndl > 0) light += opt.light_intensity * ndl / (1.0f + (dist / opt.light_range) * (dist / opt.light_range));
        }
        const Eigen::Vector3f c = (albedo * light).cwiseMin(1.0f).cwiseMax(0.0f) * 255.0f;
        std::uint8_t* px = rgb->at(u, v);
        for (int k = 0; k < 3; ++k) px[k] = static_cast<std::uint8_t>(std::lround(c[k]));
      }
  };
  const int threads = std::max(1, std::min(opt.threads, cam.height));
  parallel_ranges(static_cast<size_t>(cam.height), threads,
                  [&](size_t a, size_t b) { rows(static_cast<int>(a), static_cast<int>(b)); });
}

float Renderer::distance(const Eigen::Vector3f& p, float max_distance) const {
  RTCPointQuery q;
  q.x = p.x();
  q.y = p.y();
  q.z = p.z();
  q.time = 0.0f;
  q.radius = max_distance;
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  PointQueryData data{mesh_.get()};
  rtcPointQuery(impl_->scene, &q, &ctx, point_query_callback, &data);
  return q.radius;
}

namespace {
RTCRayHit intersect(RTCScene scene, const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float max_t) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  init_ray(rh, origin, dir, max_t);
  rtcIntersect1(scene, &ctx, &rh);
  return rh;
}
}  // namespace

float Renderer::cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float max_t) const {
  const RTCRayHit rh = intersect(impl_->scene, origin, dir, max_t);
  return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? std::numeric_limits<float>::infinity() : rh.ray.tfar;
}

int Renderer::cast_instance(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float max_t) const {
  const RTCRayHit rh = intersect(impl_->scene, origin, dir, max_t);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return -2;
  return mesh_->triangle_instance.empty() ? -1 : mesh_->triangle_instance[rh.hit.primID];
}

bool Renderer::occluded(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float end_slack) const {
  const Eigen::Vector3f d = b - a;
  const float len = d.norm();
  if (len <= end_slack) return false;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay ray;
  ray.org_x = a.x();
  ray.org_y = a.y();
  ray.org_z = a.z();
  ray.dir_x = d.x() / len;
  ray.dir_y = d.y() / len;
  ray.dir_z = d.z() / len;
  ray.tnear = 0.0f;
  ray.tfar = len - end_slack;
  ray.time = 0.0f;
  ray.mask = 0xFFFFFFFFu;
  ray.id = 0;
  ray.flags = 0;
  rtcOccluded1(impl_->scene, &ctx, &ray);
  return ray.tfar < 0;  // Embree sets tfar to -inf on a hit
}

}  // namespace qnav::sim

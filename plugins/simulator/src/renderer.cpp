#include "qnav/sim/renderer.hpp"

#include <embree3/rtcore.h>

#include <sched.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "qnav/sim/parallel_ranges.hpp"
#include "qnav/error.hpp"
#include "qnav/evaluation/thread_share.hpp"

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

PointLights::PointLights(const std::vector<Eigen::Vector3f>& lights, float intensity, float range)
    : count_(lights.size()), intensity_(intensity), range_(range) {
  // Padded to whole groups of four; padding lanes are never added (see add()).
  const size_t padded = (count_ + 3) / 4 * 4;
  x_.assign(padded, 0.0f);
  y_.assign(padded, 0.0f);
  z_.assign(padded, 0.0f);
  for (size_t i = 0; i < count_; ++i) {
    x_[i] = lights[i].x();
    y_[i] = lights[i].y();
    z_[i] = lights[i].z();
  }
}

// Each term is the Eigen expression it replaces, operation for operation:
//   to = l - p; dist = to.norm(); skip if dist < 1e-3; ndl = n.dot(to / dist);
//   if (ndl > 0) light += intensity * ndl / (1 + (dist / range) * (dist / range))
// with Eigen's sum order for three terms, a + (b + c), in squaredNorm() and dot(). Four lights
// are computed at once (SSE's add, mul, div and sqrt round exactly as the scalar ones), and
// the terms are added to `light` one by one in the lights' order, so the sum is the same float.
float PointLights::add(float light, const Eigen::Vector3f& p, const Eigen::Vector3f& n) const {
#if defined(__SSE2__)
  const __m128 px = _mm_set1_ps(p.x()), py = _mm_set1_ps(p.y()), pz = _mm_set1_ps(p.z());
  const __m128 nx = _mm_set1_ps(n.x()), ny = _mm_set1_ps(n.y()), nz = _mm_set1_ps(n.z());
  const __m128 intensity = _mm_set1_ps(intensity_), range = _mm_set1_ps(range_), one = _mm_set1_ps(1.0f),
               nearest = _mm_set1_ps(1e-3f), zero = _mm_setzero_ps();
  alignas(16) float term[4];
  for (size_t j = 0; j < count_; j += 4) {
    const __m128 tx = _mm_sub_ps(_mm_loadu_ps(&x_[j]), px), ty = _mm_sub_ps(_mm_loadu_ps(&y_[j]), py),
                 tz = _mm_sub_ps(_mm_loadu_ps(&z_[j]), pz);
    const __m128 dist =
        _mm_sqrt_ps(_mm_add_ps(_mm_mul_ps(tx, tx), _mm_add_ps(_mm_mul_ps(ty, ty), _mm_mul_ps(tz, tz))));
    const __m128 ux = _mm_div_ps(tx, dist), uy = _mm_div_ps(ty, dist), uz = _mm_div_ps(tz, dist);
    const __m128 ndl = _mm_add_ps(_mm_mul_ps(nx, ux), _mm_add_ps(_mm_mul_ps(ny, uy), _mm_mul_ps(nz, uz)));
    const __m128 q = _mm_div_ps(dist, range);
    _mm_store_ps(term, _mm_div_ps(_mm_mul_ps(intensity, ndl), _mm_add_ps(one, _mm_mul_ps(q, q))));
    // Not (dist < 1e-3) and ndl > 0; a NaN distance fails both, as it fails ndl > 0 in the scalar form.
    const int use = _mm_movemask_ps(_mm_and_ps(_mm_cmpge_ps(dist, nearest), _mm_cmpgt_ps(ndl, zero)));
    const size_t lanes = std::min<size_t>(4, count_ - j);
    for (size_t k = 0; k < lanes; ++k)
      if (use & (1 << k)) light += term[k];
  }
  return light;
#else
  for (size_t j = 0; j < count_; ++j) {
    const Eigen::Vector3f to = Eigen::Vector3f(x_[j], y_[j], z_[j]) - p;
    const float dist = to.norm();
    if (dist < 1e-3f) continue;
    const float ndl = n.dot(to / dist);
    if (ndl > 0) light += intensity_ * ndl / (1.0f + (dist / range_) * (dist / range_));
  }
  return light;
#endif
}

struct Renderer::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  PointLights point_lights;
  RenderOptions options;
  int threads = 1;  // render_threads_for(options.threads), fixed at construction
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

// k / 255.0f for every byte: the same quotients the division gives, without dividing.
struct ByteToUnit {
  float v[256];
  ByteToUnit() {
    for (int k = 0; k < 256; ++k) v[k] = static_cast<float>(k) / 255.0f;
  }
};
const ByteToUnit kByteToUnit;

// i mod n in [0, n) (textures repeat). Texture coordinates of a hit land within one period of
// the image almost always, so the two integer divisions are kept for the rest.
inline int wrap(int i, int n) {
  if (i >= 0 && i < n) return i;
  if (i < 0 && i >= -n) return i + n;
  if (i >= n && i - n < n) return i - n;
  return ((i % n) + n) % n;
}

Eigen::Vector3f sample_texture(const Texture& tex, float u, float v) {
  // OBJ convention: v = 0 at the bottom row; textures are stored top row first.
  const float x = (u - std::floor(u)) * tex.width - 0.5f;
  const float y = (1.0f - (v - std::floor(v))) * tex.height - 0.5f;
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const float fx = x - x0, fy = y - y0;
  const int xa = wrap(x0, tex.width), xb = wrap(x0 + 1, tex.width);
  const int ya = wrap(y0, tex.height), yb = wrap(y0 + 1, tex.height);
  const std::uint8_t* rows[2] = {tex.rgb.data() + static_cast<size_t>(ya) * tex.width * 3,
                                 tex.rgb.data() + static_cast<size_t>(yb) * tex.width * 3};
  const std::uint8_t *p00 = rows[0] + xa * 3, *p10 = rows[0] + xb * 3, *p01 = rows[1] + xa * 3, *p11 = rows[1] + xb * 3;
  const float* unit = kByteToUnit.v;
  Eigen::Vector3f out;
  for (int k = 0; k < 3; ++k)
    out[k] = (1 - fy) * ((1 - fx) * unit[p00[k]] + fx * unit[p10[k]]) + fy * ((1 - fx) * unit[p01[k]] + fx * unit[p11[k]]);
  return out;
}

// std::lround for a colour channel in [0, 255]: floor plus one from a fraction of one half up
// (exact: c - floor(c) has no rounding error there). Anything else (NaN) goes to std::lround.
inline std::uint8_t round_channel(float c) {
  if (c >= 0.0f && c <= 255.0f) {
    const int i = static_cast<int>(c);
    return static_cast<std::uint8_t>(i + (c - static_cast<float>(i) >= 0.5f ? 1 : 0));
  }
  return static_cast<std::uint8_t>(std::lround(c));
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

RayKernel ray_kernel_from_name(const std::string& name) {
  if (name == "single") return RayKernel::single;
  if (name == "packets") return RayKernel::packets;
  if (name == "coherent") return RayKernel::coherent;
  throw Error("renderer: unknown ray kernel '" + name + "' (single, packets or coherent)");
}

int render_threads_for(int requested) {
  int threads = std::max(1, requested);
  // A worker process of `qnav eval` shares the machine's cores with the other workers; its
  // parent says how many threads each may use (docs/evaluation_at_scale.md).
  if (const char* env = std::getenv("QNAV_RENDER_THREADS")) {
    char* end = nullptr;
    const long n = std::strtol(env, &end, 10);
    if (end != env && *end == '\0' && n >= 1 && n <= 64) threads = static_cast<int>(n);
  }
  // More threads than the CPUs this process may run on (taskset, a container, Slurm's
  // --cpus-per-task) only take turns on them, and each frame waits for the slowest slice.
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0) threads = std::min(threads, CPU_COUNT(&set));
  return threads;
}

Renderer::Renderer(std::shared_ptr<const TriMesh> mesh, std::vector<Eigen::Vector3f> lights, RenderOptions options)
    : mesh_(std::move(mesh)), impl_(std::make_unique<Impl>()) {
  if (!mesh_ || mesh_->triangles.empty()) throw Error("renderer: the scene mesh has no triangles");
  mesh_->validate("renderer scene");
  impl_->point_lights = PointLights(lights, options.light_intensity, options.light_range);
  impl_->options = options;
  impl_->threads = render_threads_for(options.threads);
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

  // The direction's image-plane offsets depend on the column or the row alone: once per frame.
  std::vector<float> col_a(static_cast<size_t>(std::max(0, cam.width))), row_b(static_cast<size_t>(std::max(0, cam.height)));
  for (int u = 0; u < cam.width; ++u) col_a[u] = static_cast<float>((u - cam.cx) / cam.fx);
  for (int v = 0; v < cam.height; ++v) row_b[v] = static_cast<float>((v - cam.cy) / cam.fy);
  // direction(u, v) = (fwd - a_u * left) - b_v * up, coefficient by coefficient as Eigen
  // evaluated `fwd - col_a[u] * left - row_b[v] * up` (Vector3f is not vectorised): the products
  // are taken once per column and row, the same floats.
  std::vector<float> left_x(col_a.size()), left_y(col_a.size()), left_z(col_a.size());
  for (size_t u = 0; u < col_a.size(); ++u) {
    left_x[u] = col_a[u] * left.x();
    left_y[u] = col_a[u] * left.y();
    left_z[u] = col_a[u] * left.z();
  }
  std::vector<float> up_x(row_b.size()), up_y(row_b.size()), up_z(row_b.size());
  for (size_t v = 0; v < row_b.size(); ++v) {
    up_x[v] = row_b[v] * up.x();
    up_y[v] = row_b[v] * up.y();
    up_z[v] = row_b[v] * up.z();
  }
  const PointLights& point_lights = impl_->point_lights;

  // One pixel from its ray's hit: depth, instance and (when asked) colour.
  // A pixel's depth and instance from its hit; false for a surface too near to measure
  // (depth 0, as RGB-D sensors report; no instance, no colour).
  auto depth_and_instance = [&](int u, int v, float tfar, unsigned prim) {
    if (tfar < min_t) {
      if (depth) *depth->at(u, v) = 0.0f;
      return false;
    }
    if (depth) *depth->at(u, v) = tfar;
    if (ids) *ids->at(u, v) = mesh.triangle_instance.empty() ? -1 : mesh.triangle_instance[prim];
    return true;
  };
  auto shade = [&](int u, int v, const Eigen::Vector3f& dir, float tfar, unsigned prim, float bu, float bv,
                   const Eigen::Vector3f& ng) {
    if (!depth_and_instance(u, v, tfar, prim) || !rgb) return;
    const Material& m = mesh.materials[mesh.triangle_material[prim]];
    Eigen::Vector3f albedo = m.diffuse;
    if (m.texture && m.texture->width > 0 && !mesh.uvs.empty()) {
      const Eigen::Vector3i& t = mesh.triangles[prim];
      const Eigen::Vector2f uv = (1 - bu - bv) * mesh.uvs[t[0]] + bu * mesh.uvs[t[1]] + bv * mesh.uvs[t[2]];
      albedo = albedo.cwiseProduct(sample_texture(*m.texture, uv.x(), uv.y())) * 1.25f;
    }
    Eigen::Vector3f n = ng;
    n.normalize();
    const Eigen::Vector3f view = -dir.normalized();
    if (n.dot(view) < 0) n = -n;  // two-sided: models are not always closed or consistently wound
    const Eigen::Vector3f p = origin + tfar * dir;
    const float light = point_lights.add(opt.ambient + opt.headlight * n.dot(view), p, n);
    const Eigen::Vector3f c = (albedo * light).cwiseMin(1.0f).cwiseMax(0.0f) * 255.0f;
    std::uint8_t* px = rgb->at(u, v);
    for (int k = 0; k < 3; ++k) px[k] = round_channel(c[k]);
  };
  // Optical axis = body x; image right = -body y; image down = -body z. The forward component
  // of the direction is 1, so the hit distance t is the z-depth itself.
  // b = b_v * up of the ray's row (the packet kernel reads it once per row).
  auto direction_in_row = [&](int u, float bx, float by, float bz) {
    return Eigen::Vector3f((fwd.x() - left_x[u]) - bx, (fwd.y() - left_y[u]) - by, (fwd.z() - left_z[u]) - bz);
  };
  auto direction = [&](int u, int v) { return direction_in_row(u, up_x[v], up_y[v], up_z[v]); };

  auto rows = [&](int v0, int v1) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    for (int v = v0; v < v1; ++v)
      for (int u = 0; u < cam.width; ++u) {
        const Eigen::Vector3f dir = direction(u, v);
        init_ray(rh, origin, dir, max_t);
        rtcIntersect1(impl_->scene, &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;  // no return: +Inf depth
        shade(u, v, dir, rh.ray.tfar, rh.hit.primID, rh.hit.u, rh.hit.v,
              Eigen::Vector3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z));
      }
  };
  // The same rays sixteen at a time (16 pixels of one row) through Embree's packet kernel. Its
  // incoherent traversal gives each ray the hit rtcIntersect1 gives it (checked pixel by pixel
  // in the tests); the coherent hint traverses the packet's frustum and may not.
  auto rows16 = [&](int v0, int v1) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    if (opt.rays == RayKernel::coherent) ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    // Embree writes only tfar and the hit: the rest of the packet is set once per slice.
    for (int k = 0; k < 16; ++k) {
      rh.ray.org_x[k] = origin.x();
      rh.ray.org_y[k] = origin.y();
      rh.ray.org_z[k] = origin.z();
      rh.ray.tnear[k] = 0.0f;
      rh.ray.time[k] = 0.0f;
      rh.ray.mask[k] = 0xFFFFFFFFu;
      rh.ray.id[k] = 0;
      rh.ray.flags[k] = 0;
    }
    for (int v = v0; v < v1; ++v) {
      const float bx = up_x[v], by = up_y[v], bz = up_z[v];
      for (int u0 = 0; u0 < cam.width; u0 += 16) {
        for (int k = 0; k < 16; ++k) {
          const bool in = u0 + k < cam.width;
          valid[k] = in ? -1 : 0;
          const Eigen::Vector3f d = in ? direction_in_row(u0 + k, bx, by, bz) : fwd;
          rh.ray.dir_x[k] = d.x();
          rh.ray.dir_y[k] = d.y();
          rh.ray.dir_z[k] = d.z();
          rh.ray.tfar[k] = max_t;
          rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
          rh.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, impl_->scene, &ctx, &rh);
        for (int k = 0; k < 16; ++k) {
          if (!valid[k] || rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) continue;  // no return: +Inf depth
          // Depth and instance only (most frames) without the shading call.
          if (!rgb) {
            depth_and_instance(u0 + k, v, rh.ray.tfar[k], rh.hit.primID[k]);
            continue;
          }
          shade(u0 + k, v, Eigen::Vector3f(rh.ray.dir_x[k], rh.ray.dir_y[k], rh.ray.dir_z[k]), rh.ray.tfar[k],
                rh.hit.primID[k], rh.hit.u[k], rh.hit.v[k], Eigen::Vector3f(rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]));
        }
      }
    }
  };
  const bool packets = opt.rays != RayKernel::single;
  const int threads = frame_threads(cam.height);
  parallel_ranges(static_cast<size_t>(cam.height), threads,
                  [&](size_t a, size_t b) {
                    if (packets) rows16(static_cast<int>(a), static_cast<int>(b));
                    else rows(static_cast<int>(a), static_cast<int>(b));
                  });
}

int Renderer::frame_threads(int rows) const {
  // More threads when the eval parent hands this worker the cores of idle ones.
  return std::max(1, std::min(std::max(impl_->threads, thread_share()), rows));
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

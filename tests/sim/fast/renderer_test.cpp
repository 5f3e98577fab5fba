// Embree renderer on a hand-built analytic scene: z-depth, instance ids, pinhole extents, yaw, RGB, distance, occlusion.
#include <gtest/gtest.h>

#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <thread>

#include "qnav/evaluation/thread_share.hpp"
#include "qnav/sim/renderer.hpp"
#include "../../mesh_util.hpp"

namespace qnav::sim {
namespace {

using qnav::test::add_box;

// A horizontal quad at height z (two triangles).
void add_floor(TriMesh& m, float x0, float y0, float x1, float y1, float z, int instance, int material) {
  const int base = static_cast<int>(m.positions.size());
  m.positions.emplace_back(x0, y0, z);
  m.positions.emplace_back(x1, y0, z);
  m.positions.emplace_back(x1, y1, z);
  m.positions.emplace_back(x0, y1, z);
  m.triangles.emplace_back(base, base + 1, base + 2);
  m.triangles.emplace_back(base, base + 2, base + 3);
  for (int t = 0; t < 2; ++t) {
    m.triangle_material.push_back(material);
    m.triangle_instance.push_back(instance);
  }
}

// The scene: a floor (structure) at z = 0 over x in [-1, 20], y in [-20, 20], and a box
// (instance 7) over x in [3, 4], y in [-0.5, 0.5], z in [0.5, 1.5], floating above it.
constexpr float kFaceX = 3.0f, kBoxHalfY = 0.5f, kBoxZ0 = 0.5f, kBoxZ1 = 1.5f;

std::shared_ptr<TriMesh> analytic_scene() {
  auto m = std::make_shared<TriMesh>();
  Material grey;
  grey.name = "grey";
  grey.diffuse = Eigen::Vector3f(0.7f, 0.7f, 0.7f);
  Material red;
  red.name = "red";
  red.diffuse = Eigen::Vector3f(0.9f, 0.1f, 0.1f);
  m->materials = {grey, red};
  add_floor(*m, -1.0f, -20.0f, 20.0f, 20.0f, 0.0f, -1, 0);
  add_box(*m, Eigen::Vector3f(kFaceX, -kBoxHalfY, kBoxZ0), Eigen::Vector3f(kFaceX + 1.0f, kBoxHalfY, kBoxZ1), 7, 1);
  return m;
}

struct Analytic {
  int id = -1;  // 7 box, -1 floor or nothing
  bool hit = false;
  double depth = std::numeric_limits<double>::quiet_NaN();
};

// What the pixel (u, v) of a level camera at `cam_pos` looking along +x sees in analytic_scene().
// `margin` is how far (metres) inside or outside the face a ray must pass to count as certain.
Analytic expected_pixel(const CameraModel& cam, const Eigen::Vector3d& cam_pos, int u, int v, bool* certain) {
  const double a = (u - cam.cx) / cam.fx, b = (v - cam.cy) / cam.fy;
  // Direction (1, -a, -b): z-depth along x equals the ray parameter.
  Analytic out;
  *certain = true;
  const double t_face = kFaceX - cam_pos.x();
  const double y = cam_pos.y() - a * t_face, z = cam_pos.z() - b * t_face;
  const double inside = std::min({kBoxHalfY - std::abs(y), z - kBoxZ0, kBoxZ1 - z});
  if (std::abs(inside) < 1e-3) *certain = false;
  if (t_face > 0 && inside > 0 && t_face <= cam.max_depth) {
    out.id = 7;
    out.hit = true;
    out.depth = t_face;
    return out;
  }
  if (b > 0) {
    const double t_floor = cam_pos.z() / b;
    if (std::abs(t_floor - cam.max_depth) < 1e-3) *certain = false;
    if (t_floor <= cam.max_depth && t_floor >= cam.min_depth) {
      out.hit = true;
      out.depth = t_floor;
    }
  }
  return out;
}

class RendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    mesh_ = analytic_scene();
    renderer_ = std::make_unique<Renderer>(mesh_, std::vector<Eigen::Vector3f>{Eigen::Vector3f(1, 0, 2.5f)});
    cam_ = CameraModel::from_fov(256, 256, 90, 90);
  }
  std::shared_ptr<TriMesh> mesh_;
  std::unique_ptr<Renderer> renderer_;
  CameraModel cam_;
};

TEST_F(RendererTest, PinholeIntrinsicsFromFov) {
  EXPECT_NEAR(cam_.fx, 128.0, 1e-9);
  EXPECT_NEAR(cam_.fy, 128.0, 1e-9);
  EXPECT_NEAR(cam_.cx, 127.5, 1e-12);
  EXPECT_NEAR(cam_.cy, 127.5, 1e-12);
  const CameraModel wide = CameraModel::from_fov(200, 100, 120, 60);
  EXPECT_NEAR(wide.fx, 100.0 / std::tan(M_PI / 3), 1e-9);
  EXPECT_NEAR(wide.fy, 50.0 / std::tan(M_PI / 6), 1e-9);
  EXPECT_NEAR(wide.cx, 99.5, 1e-12);
  EXPECT_NEAR(wide.cy, 49.5, 1e-12);
}

TEST_F(RendererTest, DepthIdsAndRgbMatchTheAnalyticScene) {
  const Eigen::Vector3d pos(0, 0, 1);
  ImageRGB rgb;
  DepthImage depth;
  InstanceImage ids;
  renderer_->render(Pose::from_position_yaw(pos, 0.0), cam_, &rgb, &depth, &ids);
  ASSERT_EQ(depth.width, 256);
  ASSERT_EQ(depth.height, 256);
  ASSERT_EQ(ids.width, 256);
  ASSERT_EQ(rgb.width, 256);
  int face_pixels = 0, floor_pixels = 0, miss_pixels = 0, uncertain = 0;
  for (int v = 0; v < cam_.height; ++v)
    for (int u = 0; u < cam_.width; ++u) {
      bool certain = true;
      const Analytic e = expected_pixel(cam_, pos, u, v, &certain);
      if (!certain) {
        ++uncertain;
        continue;
      }
      const float d = *depth.at(u, v);
      const int id = *ids.at(u, v);
      const std::uint8_t* px = rgb.at(u, v);
      const int brightness = px[0] + px[1] + px[2];
      if (e.id == 7) {
        ++face_pixels;
        ASSERT_EQ(id, 7) << "pixel " << u << "," << v;
        ASSERT_NEAR(d, kFaceX, 1e-3) << "pixel " << u << "," << v;  // z-depth: the same on the whole face
        ASSERT_GT(brightness, 0);
        ASSERT_GT(px[0], px[1]) << "the box is red";
      } else if (e.hit) {
        ++floor_pixels;
        ASSERT_EQ(id, -1) << "pixel " << u << "," << v;
        ASSERT_NEAR(d, e.depth, 1e-3) << "pixel " << u << "," << v;
        ASSERT_GT(brightness, 0);
      } else {
        ++miss_pixels;
        ASSERT_EQ(id, -1) << "pixel " << u << "," << v;
        ASSERT_TRUE(std::isinf(d) && d > 0) << "pixel " << u << "," << v << " depth " << d;  // no return: +Inf
        ASSERT_EQ(brightness, 0) << "pixel " << u << "," << v;
      }
    }
  // All three kinds of pixel occur in quantity, and almost no pixel is on a boundary.
  EXPECT_GT(face_pixels, 40 * 40);
  EXPECT_GT(floor_pixels, 1000);
  EXPECT_GT(miss_pixels, 1000);
  EXPECT_LT(uncertain, 20);
}

TEST_F(RendererTest, FaceExtentMatchesThePinholeProjection) {
  InstanceImage ids;
  DepthImage depth;
  renderer_->render(Pose::from_position_yaw(Eigen::Vector3d(0, 0, 1), 0.0), cam_, nullptr, &depth, &ids);
  int umin = 1 << 30, umax = -1, vmin = 1 << 30, vmax = -1;
  for (int v = 0; v < ids.height; ++v)
    for (int u = 0; u < ids.width; ++u)
      if (*ids.at(u, v) == 7) {
        umin = std::min(umin, u);
        umax = std::max(umax, u);
        vmin = std::min(vmin, v);
        vmax = std::max(vmax, v);
      }
  ASSERT_GE(umax, 0) << "the box is not in view";
  // u = cx - fx * y / x, v = cy - fy * (z - z_cam) / x, with x = 3 m to the face.
  const double fx = 128.0, fy = 128.0, cx = 127.5, cy = 127.5, d = kFaceX;
  const double u_left = cx - fx * kBoxHalfY / d, u_right = cx + fx * kBoxHalfY / d;
  const double v_top = cy - fy * (kBoxZ1 - 1.0) / d, v_bottom = cy - fy * (kBoxZ0 - 1.0) / d;
  EXPECT_LE(std::abs(umin - u_left), 1.0);
  EXPECT_LE(std::abs(umax - u_right), 1.0);
  EXPECT_LE(std::abs(vmin - v_top), 1.0);
  EXPECT_LE(std::abs(vmax - v_bottom), 1.0);
}

TEST_F(RendererTest, ImageAxesFollowTheBodyFrame) {
  // Camera shifted to y = -1: the box is on the body's left (+y), so in the left half of the
  // image (image right = -body y); camera lowered to z = 0.5: the box is above (image up).
  InstanceImage ids;
  DepthImage depth;
  renderer_->render(Pose::from_position_yaw(Eigen::Vector3d(0, -1, 0.5), 0.0), cam_, nullptr, &depth, &ids);
  int n_front = 0, n_all = 0;
  double su = 0, sv = 0;
  for (int v = 0; v < ids.height; ++v)
    for (int u = 0; u < ids.width; ++u) {
      if (*ids.at(u, v) != 7) continue;
      ++n_all;
      EXPECT_LT(u, 127.5) << "box pixel right of the centre";
      EXPECT_LT(v, 127.5) << "box pixel below the centre";
      if (std::abs(*depth.at(u, v) - kFaceX) > 1e-3) continue;  // the side face y = -0.5 is visible too
      ++n_front;
      su += u;
      sv += v;
    }
  ASSERT_GT(n_front, 100);
  EXPECT_GT(n_all, n_front) << "the side face facing the camera is seen";
  // Front face: y in [0.5, 1.5] relative, u in [127.5 - 64, 127.5 - 21.3]; z in [0, 1] relative, v in [84.8, 127.5].
  EXPECT_NEAR(su / n_front, 127.5 - 128.0 * 1.0 / 3.0, 1.0);
  EXPECT_NEAR(sv / n_front, 127.5 - 128.0 * 0.5 / 3.0, 1.0);
}

TEST_F(RendererTest, YawTurnsTheView) {
  InstanceImage ids;
  DepthImage depth;
  auto count7 = [&] {
    int n = 0;
    for (int v : ids.data) n += v == 7;
    return n;
  };
  // Looking along +y from (0, 0, 1): the box (at +x) is 90 degrees to the right, out of a 90 degree view.
  renderer_->render(Pose::from_position_yaw(Eigen::Vector3d(0, 0, 1), M_PI / 2), cam_, nullptr, &depth, &ids);
  EXPECT_EQ(count7(), 0);
  renderer_->render(Pose::from_position_yaw(Eigen::Vector3d(0, 0, 1), M_PI), cam_, nullptr, &depth, &ids);
  EXPECT_EQ(count7(), 0);
  // From (3.5, -3, 1) looking along +y the face y = -0.5 is 2.5 m ahead and fronto-parallel.
  renderer_->render(Pose::from_position_yaw(Eigen::Vector3d(3.5, -3, 1), M_PI / 2), cam_, nullptr, &depth, &ids);
  const int seen = count7();
  EXPECT_GT(seen, 40 * 40);
  for (size_t i = 0; i < ids.data.size(); ++i)
    if (ids.data[i] == 7) {
      ASSERT_NEAR(depth.data[i], 2.5f, 1e-3);
    }
  // The same place looking the other way sees nothing of the box.
  renderer_->render(Pose::from_position_yaw(Eigen::Vector3d(3.5, -3, 1), -M_PI / 2), cam_, nullptr, &depth, &ids);
  EXPECT_EQ(count7(), 0);
}

TEST_F(RendererTest, ThreadCountDoesNotChangeTheImage) {
  const Pose pose = Pose::from_position_yaw(Eigen::Vector3d(0.3, 0.2, 1.1), 0.1);
  ImageRGB rgb_ref;
  DepthImage depth_ref;
  InstanceImage ids_ref;
  RenderOptions one;
  one.threads = 1;
  Renderer single(mesh_, {Eigen::Vector3f(1, 0, 2.5f)}, one);
  single.render(pose, cam_, &rgb_ref, &depth_ref, &ids_ref);
  for (int threads : {2, 3, 7}) {
    RenderOptions o;
    o.threads = threads;
    Renderer r(mesh_, {Eigen::Vector3f(1, 0, 2.5f)}, o);
    ImageRGB rgb;
    DepthImage depth;
    InstanceImage ids;
    r.render(pose, cam_, &rgb, &depth, &ids);
    EXPECT_EQ(rgb.data, rgb_ref.data) << threads << " threads";
    EXPECT_EQ(ids.data, ids_ref.data) << threads << " threads";
    ASSERT_EQ(depth.data.size(), depth_ref.data.size());
    for (size_t i = 0; i < depth.data.size(); ++i) {
      const float a = depth.data[i], b = depth_ref.data[i];
      ASSERT_TRUE((std::isnan(a) && std::isnan(b)) || a == b) << threads << " threads, pixel " << i;
    }
  }
}

TEST_F(RendererTest, DistanceToTheNearestSurface) {
  // In front of the face's centre: 0.5 m to the face, 1 m to the floor.
  EXPECT_NEAR(renderer_->distance(Eigen::Vector3f(2.5f, 0, 1), 10.0f), 0.5f, 1e-4);
  // Beside the face: nearest is the vertical edge at x = 3, y = 0.5.
  EXPECT_NEAR(renderer_->distance(Eigen::Vector3f(2.5f, 0.8f, 1), 10.0f), std::sqrt(0.25f + 0.09f), 1e-4);
  // Above the box: 0.3 m to its top (z = 1.5), 1.8 m to the floor.
  EXPECT_NEAR(renderer_->distance(Eigen::Vector3f(3.5f, 0.1f, 1.8f), 10.0f), 0.3f, 1e-4);
  // Far from the box: the floor.
  EXPECT_NEAR(renderer_->distance(Eigen::Vector3f(10.0f, 10.0f, 0.7f), 10.0f), 0.7f, 1e-4);
  // Capped at max_distance when nothing is nearer.
  EXPECT_FLOAT_EQ(renderer_->distance(Eigen::Vector3f(2.0f, 0, 1.2f), 0.25f), 0.25f);
  // Inside the box: distance to its nearest face (x = 3 is 0.1 m away).
  EXPECT_NEAR(renderer_->distance(Eigen::Vector3f(3.1f, 0, 1), 10.0f), 0.1f, 1e-4);
}

TEST_F(RendererTest, CastAndCastInstance) {
  EXPECT_NEAR(renderer_->cast(Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(1, 0, 0), 10.0f), 3.0f, 1e-4);
  EXPECT_TRUE(std::isinf(renderer_->cast(Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(1, 0, 0), 2.9f)));
  EXPECT_NEAR(renderer_->cast(Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(0, 0, -1), 10.0f), 1.0f, 1e-4);
  EXPECT_EQ(renderer_->cast_instance(Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(1, 0, 0), 10.0f), 7);
  EXPECT_EQ(renderer_->cast_instance(Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(0, 0, -1), 10.0f), -1);
  EXPECT_EQ(renderer_->cast_instance(Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(0, 0, 1), 10.0f), -2);
}

TEST_F(RendererTest, Occluded) {
  const Eigen::Vector3f a(0, 0, 1);
  EXPECT_TRUE(renderer_->occluded(a, Eigen::Vector3f(5, 0, 1)));          // through the box
  EXPECT_FALSE(renderer_->occluded(a, Eigen::Vector3f(2.9f, 0, 1)));      // stops short of it
  EXPECT_TRUE(renderer_->occluded(a, Eigen::Vector3f(3.05f, 0, 1)));      // just into it
  EXPECT_FALSE(renderer_->occluded(a, Eigen::Vector3f(3.05f, 0, 1), 0.1f));  // the end slack ignores the hit
  EXPECT_FALSE(renderer_->occluded(a, Eigen::Vector3f(5, 0, 2)));         // over the top: z = 1.6 at x = 3
  EXPECT_TRUE(renderer_->occluded(Eigen::Vector3f(5, 0, 1), Eigen::Vector3f(5, 0, -1)));  // through the floor
  EXPECT_FALSE(renderer_->occluded(a, Eigen::Vector3f(5, 0, 1), 6.0f));   // slack longer than the segment
  EXPECT_TRUE(renderer_->occluded(Eigen::Vector3f(5, 0, 1), a));          // either direction
}

TEST(ClosestPointOnTriangle, VertexEdgeAndFaceRegions) {
  const Eigen::Vector3f a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  auto near = [](const Eigen::Vector3f& got, const Eigen::Vector3f& want) {
    return (got - want).norm() < 1e-6f;
  };
  // Vertex regions.
  EXPECT_TRUE(near(closest_point_on_triangle({-1, -1, 0.5f}, a, b, c), a));
  EXPECT_TRUE(near(closest_point_on_triangle({2, -0.5f, 1}, a, b, c), b));
  EXPECT_TRUE(near(closest_point_on_triangle({-0.5f, 2, -1}, a, b, c), c));
  // Edge regions.
  EXPECT_TRUE(near(closest_point_on_triangle({0.5f, -1, 2}, a, b, c), {0.5f, 0, 0}));
  EXPECT_TRUE(near(closest_point_on_triangle({-1, 0.25f, 0}, a, b, c), {0, 0.25f, 0}));
  EXPECT_TRUE(near(closest_point_on_triangle({1, 1, 3}, a, b, c), {0.5f, 0.5f, 0}));
  // Face region: the orthogonal projection.
  EXPECT_TRUE(near(closest_point_on_triangle({0.2f, 0.3f, 5}, a, b, c), {0.2f, 0.3f, 0}));
  EXPECT_TRUE(near(closest_point_on_triangle({0.2f, 0.3f, -5}, a, b, c), {0.2f, 0.3f, 0}));
}

TEST(ClosestPointOnTriangle, AgreesWithDenseSamplingOnRandomTriangles) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  constexpr int kSteps = 200;
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Vector3f a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng));
    if ((b - a).cross(c - a).norm() < 0.2f) continue;  // skip near-degenerate triangles
    const Eigen::Vector3f p(u(rng), u(rng), u(rng));
    const Eigen::Vector3f q = closest_point_on_triangle(p, a, b, c);
    // q lies on the triangle: barycentric coordinates in [0, 1].
    const Eigen::Vector3f n = (b - a).cross(c - a);
    EXPECT_LT(std::abs((q - a).dot(n.normalized())), 1e-4f);
    const float area = n.norm();
    const float wa = (b - q).cross(c - q).norm() / area, wb = (c - q).cross(a - q).norm() / area,
                wc = (a - q).cross(b - q).norm() / area;
    EXPECT_NEAR(wa + wb + wc, 1.0f, 1e-3f);
    // No sample of the triangle is nearer than q.
    float best = std::numeric_limits<float>::infinity();
    for (int i = 0; i <= kSteps; ++i)
      for (int j = 0; i + j <= kSteps; ++j) {
        const float s = static_cast<float>(i) / kSteps, t = static_cast<float>(j) / kSteps;
        best = std::min(best, (a + s * (b - a) + t * (c - a) - p).norm());
      }
    const float got = (q - p).norm();
    EXPECT_LE(got, best + 1e-4f);
    EXPECT_GE(got, best - 0.03f);  // the sampling grid is within ~2 cm of every point
  }
}

// The renderer adds the point lights four at a time; the sum must be the float the plain
// per-light Eigen loop (the lighting model as first written) gives, bit for bit, for any
// number of lights, lights within 1 mm of the point and lights behind the surface.
TEST(PointLights, AddTheSameFloatAsThePerLightLoop) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-4.0f, 4.0f), s(0.0f, 1.0f);
  const float intensity = 0.55f, range = 4.0f;
  int compared = 0, lit = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const Eigen::Vector3f p(u(rng), u(rng), u(rng));
    const Eigen::Vector3f n = Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized();
    std::vector<Eigen::Vector3f> lights(static_cast<size_t>(trial % 11));
    for (auto& l : lights) l = s(rng) < 0.1f ? p + Eigen::Vector3f::Constant(2e-4f) : Eigen::Vector3f(u(rng), u(rng), u(rng));
    const float start = 0.45f + 0.35f * s(rng);
    float expected = start;
    for (const auto& l : lights) {
      const Eigen::Vector3f to = l - p;
      const float dist = to.norm();
      if (dist < 1e-3f) continue;
      const float ndl = n.dot(to / dist);
      if (ndl > 0) expected += intensity * ndl / (1.0f + (dist / range) * (dist / range));
    }
    const float got = PointLights(lights, intensity, range).add(start, p, n);
    std::uint32_t a, b;
    std::memcpy(&a, &expected, 4);
    std::memcpy(&b, &got, 4);
    ASSERT_EQ(a, b) << "trial " << trial << ": " << expected << " vs " << got << " with " << lights.size() << " lights";
    ++compared;
    lit += got != start;
  }
  EXPECT_EQ(compared, 4000);
  EXPECT_GT(lit, 2000);  // most points are lit by some light
}

TEST(RenderThreads, EnvironmentOverridesAndTheAffinityMaskCaps) {
  const char* before = std::getenv("QNAV_RENDER_THREADS");
  const std::string saved = before ? before : "";
  cpu_set_t set;
  CPU_ZERO(&set);
  ASSERT_EQ(::sched_getaffinity(0, sizeof set, &set), 0);
  const int cpus = CPU_COUNT(&set);
  ::unsetenv("QNAV_RENDER_THREADS");
  EXPECT_EQ(render_threads_for(1), 1);
  EXPECT_EQ(render_threads_for(64), std::min(64, cpus));
  ::setenv("QNAV_RENDER_THREADS", "1", 1);
  EXPECT_EQ(render_threads_for(8), 1);
  ::setenv("QNAV_RENDER_THREADS", "not a number", 1);  // ignored
  EXPECT_EQ(render_threads_for(1), 1);
  if (before) ::setenv("QNAV_RENDER_THREADS", saved.c_str(), 1);
  else ::unsetenv("QNAV_RENDER_THREADS");
}

// The share of the cores a `qnav eval` parent gives a worker at the end of a run arrives as a
// SIGUSR1 with a count (sigqueue); a plain SIGUSR1 or a count out of range changes nothing. It
// raises the threads a frame renders on, never lowers them, and the frame stays the same.
TEST_F(RendererTest, TheEvalParentsShareOfTheCoresArrivesBySignalAndChangesNoPixel) {
  accept_thread_share_signal();
  set_thread_share(0);
  auto wait_for = [](int want) {
    for (int i = 0; i < 200 && thread_share() != want; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return thread_share();
  };
  ASSERT_EQ(::kill(::getpid(), SIGUSR1), 0);  // no count: ignored (and not the default action, which ends the process)
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(thread_share(), 0);
  ASSERT_TRUE(send_thread_share(::getpid(), 5000));  // out of range: ignored
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(thread_share(), 0);

  RenderOptions one;
  one.threads = 1;
  const Pose pose = Pose::from_position_yaw(Eigen::Vector3d(0.3, 0.2, 1.1), 0.1);
  ::setenv("QNAV_RENDER_THREADS", "1", 1);  // as the parent sets it for two workers on two cores
  Renderer r(mesh_, {Eigen::Vector3f(1, 0, 2.5f)}, one);
  ::unsetenv("QNAV_RENDER_THREADS");
  EXPECT_EQ(r.frame_threads(cam_.height), 1);
  ImageRGB rgb_ref, rgb;
  DepthImage depth_ref, depth;
  InstanceImage ids_ref, ids;
  r.render(pose, cam_, &rgb_ref, &depth_ref, &ids_ref);

  ASSERT_TRUE(send_thread_share(::getpid(), 3));
  ASSERT_EQ(wait_for(3), 3);
  EXPECT_EQ(r.frame_threads(cam_.height), 3);
  EXPECT_EQ(r.frame_threads(2), 2);  // never more threads than rows
  r.render(pose, cam_, &rgb, &depth, &ids);
  EXPECT_EQ(rgb.data, rgb_ref.data);
  EXPECT_EQ(ids.data, ids_ref.data);
  EXPECT_EQ(0, std::memcmp(depth.data.data(), depth_ref.data.data(), depth.data.size() * sizeof(float)));

  RenderOptions four;
  four.threads = 4;
  ::setenv("QNAV_RENDER_THREADS", "4", 1);
  Renderer more(mesh_, {Eigen::Vector3f(1, 0, 2.5f)}, four);
  ::unsetenv("QNAV_RENDER_THREADS");
  set_thread_share(0);
  const int own = more.frame_threads(cam_.height);
  EXPECT_GE(own, 1);
  set_thread_share(1);  // a share below a renderer's own count leaves it
  EXPECT_EQ(more.frame_threads(cam_.height), own);
  set_thread_share(0);
  ::signal(SIGUSR1, SIG_DFL);
}

}  // namespace
}  // namespace qnav::sim

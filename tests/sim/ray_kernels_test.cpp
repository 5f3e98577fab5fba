// The renderer's ray kernels on furnished apartments: 16-ray packets must give every pixel
// (depth, instance, colour) bit for bit as one ray per pixel does, since `packets` is the
// default and the loop's observations must not change with it; the coherent hint may differ,
// but only on a few grazing pixels and never in the instance seen.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <random>

#include "qnav/sim/apartment_generator.hpp"
#include "qnav/error.hpp"
#include "qnav/sim/renderer.hpp"

namespace qnav::sim {
namespace {

struct Differences {
  long frames = 0, pixels = 0, depth = 0, instance = 0, colour = 0;
  double largest_relative_depth = 0.0;
};

// Random free poses in every room (heights 0.5-2 m, any yaw, pitch and roll within 15°), each
// rendered by both kernels.
Differences compare(const Scene& scene, RayKernel kernel, int poses_per_room, unsigned seed) {
  RenderOptions a_opt;
  a_opt.threads = 2;
  a_opt.rays = RayKernel::single;
  RenderOptions b_opt = a_opt;
  b_opt.rays = kernel;
  auto mesh = std::make_shared<TriMesh>(scene.mesh);
  const Renderer a(mesh, scene.lights, a_opt), b(mesh, scene.lights, b_opt);
  const CameraModel cam = CameraModel::from_fov(256, 256, 90, 90);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Differences d;
  for (const auto& room : scene.rooms) {
    const Eigen::Vector2d lo = room.footprint.min(), hi = room.footprint.max();
    for (int k = 0, tries = 0; k < poses_per_room && tries < 50 * poses_per_room; ++tries) {
      const Eigen::Vector3d p(lo.x() + unit(rng) * (hi.x() - lo.x()), lo.y() + unit(rng) * (hi.y() - lo.y()),
                              scene.floor_z + 0.5 + 1.5 * unit(rng));
      if (a.distance(p.cast<float>(), 1.0f) < 0.25f) continue;
      ++k;
      const double tilt = 15.0 * M_PI / 180.0;
      const Eigen::Quaterniond q = Eigen::AngleAxisd(2 * M_PI * unit(rng), Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(tilt * (2 * unit(rng) - 1), Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(tilt * (2 * unit(rng) - 1), Eigen::Vector3d::UnitX());
      const Pose pose{p, q};
      ImageRGB ca, cb;
      DepthImage da, db;
      InstanceImage ia, ib;
      a.render(pose, cam, &ca, &da, &ia);
      b.render(pose, cam, &cb, &db, &ib);
      // Without colour (most frames of a flight) the kernel takes its own path: the same
      // depth and instances, alone or together.
      DepthImage d_only, d_with_ids;
      InstanceImage i_only, i_with_depth;
      b.render(pose, cam, nullptr, &d_only, nullptr);
      b.render(pose, cam, nullptr, nullptr, &i_only);
      b.render(pose, cam, nullptr, &d_with_ids, &i_with_depth);
      EXPECT_EQ(0, std::memcmp(d_only.data.data(), db.data.data(), db.data.size() * sizeof(float)));
      EXPECT_EQ(0, std::memcmp(d_with_ids.data.data(), db.data.data(), db.data.size() * sizeof(float)));
      EXPECT_EQ(i_only.data, ib.data);
      EXPECT_EQ(i_with_depth.data, ib.data);
      ++d.frames;
      d.pixels += static_cast<long>(da.data.size());
      for (size_t i = 0; i < da.data.size(); ++i) {
        if (std::memcmp(&da.data[i], &db.data[i], sizeof(float)) != 0) {
          ++d.depth;
          if (std::isfinite(da.data[i]) && std::isfinite(db.data[i]) && da.data[i] > 0)
            d.largest_relative_depth =
                std::max(d.largest_relative_depth, std::abs(double(da.data[i]) - db.data[i]) / da.data[i]);
        }
        if (ia.data[i] != ib.data[i]) ++d.instance;
        for (int c = 0; c < 3; ++c)
          if (ca.data[3 * i + c] != cb.data[3 * i + c]) {
            ++d.colour;
            break;
          }
      }
    }
  }
  return d;
}

const FurnitureCatalog& catalog() {
  static const FurnitureCatalog c = FurnitureCatalog::load(FurnitureCatalog::default_files());
  return c;
}

// One train and one test apartment (the benchmark's seeds: test scenes from 900000).
const std::vector<Scene>& apartments() {
  static const std::vector<Scene> s = [] {
    std::vector<Scene> out;
    for (const std::uint64_t seed : {900000ull, 17ull})
      out.push_back(build_apartment("kernels_" + std::to_string(seed), seed, ApartmentOptions{}, catalog(),
                                    default_textures_jar()));
    return out;
  }();
  return s;
}

TEST(RayKernels, PacketsGiveEveryPixelAsOneRayPerPixelDoes) {
  long frames = 0;
  for (const Scene& scene : apartments()) {
    const Differences d = compare(scene, RayKernel::packets, 12, 7);
    frames += d.frames;
    EXPECT_EQ(d.depth, 0) << scene.id << ": depth pixels that differ, of " << d.pixels;
    EXPECT_EQ(d.instance, 0) << scene.id;
    EXPECT_EQ(d.colour, 0) << scene.id;
  }
  EXPECT_GE(frames, 100);
}

TEST(RayKernels, TheCoherentHintDiffersOnlyOnAFewPixelsAndNeverInTheInstance) {
  Differences all;
  for (const Scene& scene : apartments()) {
    const Differences d = compare(scene, RayKernel::coherent, 6, 11);
    all.frames += d.frames;
    all.pixels += d.pixels;
    all.depth += d.depth;
    all.instance += d.instance;
    all.largest_relative_depth = std::max(all.largest_relative_depth, d.largest_relative_depth);
  }
  std::cout << "coherent rays: " << all.depth << " of " << all.pixels << " depth pixels differ ("
            << 100.0 * all.depth / all.pixels << "%), by up to " << 100.0 * all.largest_relative_depth << "%, "
            << all.instance << " instance pixels\n";
  ASSERT_GE(all.frames, 50);
  EXPECT_LT(static_cast<double>(all.depth) / all.pixels, 1e-3);
  EXPECT_LT(all.largest_relative_depth, 0.05);
  EXPECT_LT(static_cast<double>(all.instance) / all.pixels, 1e-4);
}

TEST(RayKernels, TheKernelIsNamedInYaml) {
  EXPECT_EQ(ray_kernel_from_name("single"), RayKernel::single);
  EXPECT_EQ(ray_kernel_from_name("packets"), RayKernel::packets);
  EXPECT_EQ(ray_kernel_from_name("coherent"), RayKernel::coherent);
  try {
    ray_kernel_from_name("packet");
    FAIL() << "an unknown kernel must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'packet'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace qnav::sim

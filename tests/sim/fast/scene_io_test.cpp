// Scene files: save_scene / load_scene round trip (GLB + JSON) and the errors for corrupt or incomplete files.
#include <gtest/gtest.h>

#include "../../test_util.hpp"

#include <stdlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include "qnav/error.hpp"
#include "qnav/sim/renderer.hpp"
#include "qnav/sim/scene.hpp"

namespace qnav::sim {
namespace {

namespace fs = std::filesystem;

using Scratch = qnav::test::TempDir;

// Appends a box with per-vertex UVs (world x, y scaled) tagged `instance`, material `material`.
void add_box(TriMesh& m, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, int instance, int material) {
  const int base = static_cast<int>(m.positions.size());
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3f p(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
    m.positions.push_back(p);
    m.uvs.emplace_back(0.5f * (p.x() + p.z()), 0.5f * p.y());
  }
  const int faces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
  for (const auto& f : faces) {
    m.triangles.emplace_back(base + f[0], base + f[1], base + f[2]);
    m.triangles.emplace_back(base + f[0], base + f[2], base + f[3]);
    m.triangle_material.insert(m.triangle_material.end(), 2, material);
    m.triangle_instance.insert(m.triangle_instance.end(), 2, instance);
  }
}

std::shared_ptr<Texture> checker_texture() {
  auto t = std::make_shared<Texture>();
  t->name = "checker.png";
  t->width = 4;
  t->height = 2;
  for (int y = 0; y < t->height; ++y)
    for (int x = 0; x < t->width; ++x) {
      const bool dark = (x + y) % 2 == 0;
      t->rgb.push_back(static_cast<std::uint8_t>(dark ? 20 + 10 * x : 240));
      t->rgb.push_back(static_cast<std::uint8_t>(dark ? 30 : 200 - 20 * y));
      t->rgb.push_back(static_cast<std::uint8_t>(dark ? 200 : 60 + 40 * x));
    }
  return t;
}

// Two instances (ids 3 and 5; 5 has two materials), textured structure (floor + a wall).
Scene small_scene() {
  Scene s;
  s.id = "tiny";
  s.floor_z = 0.0;
  s.ceiling_height = 2.6;
  s.lights = {Eigen::Vector3f(1.0f, 1.0f, 2.3f), Eigen::Vector3f(3.0f, 1.5f, 2.3f)};
  s.rooms.push_back({"kitchen", Eigen::AlignedBox2d(Eigen::Vector2d(0, 0), Eigen::Vector2d(4, 3))});
  Material tiled;
  tiled.name = "tiled";
  tiled.diffuse = Eigen::Vector3f(0.9f, 0.9f, 0.9f);
  tiled.texture = checker_texture();
  Material wood;
  wood.name = "wood";
  wood.diffuse = Eigen::Vector3f(0.6f, 0.4f, 0.2f);
  Material metal;
  metal.name = "metal";
  metal.diffuse = Eigen::Vector3f(0.3f, 0.35f, 0.4f);
  s.mesh.materials = {tiled, wood, metal};
  add_box(s.mesh, Eigen::Vector3f(-0.1f, -0.1f, -0.05f), Eigen::Vector3f(4.1f, 3.1f, 0.0f), -1, 0);  // floor slab
  add_box(s.mesh, Eigen::Vector3f(4.0f, 0.0f, 0.0f), Eigen::Vector3f(4.1f, 3.0f, 2.6f), -1, 0);     // wall
  add_box(s.mesh, Eigen::Vector3f(1.0f, 0.5f, 0.0f), Eigen::Vector3f(1.8f, 1.1f, 0.75f), 3, 1);     // table
  add_box(s.mesh, Eigen::Vector3f(2.5f, 2.0f, 0.0f), Eigen::Vector3f(3.0f, 2.6f, 0.9f), 5, 1);      // cabinet body
  add_box(s.mesh, Eigen::Vector3f(2.6f, 2.1f, 0.95f), Eigen::Vector3f(2.9f, 2.5f, 1.2f), 5, 2);     // cabinet top
  s.mesh.validate("small scene");
  auto instance = [&](int id, const std::string& category, const std::string& model, const std::string& name,
                      const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    SceneInstance i;
    i.object.id = id;
    i.object.category = category;
    i.object.model = model;
    i.object.box = Eigen::AlignedBox3d(lo, hi);
    i.name = name;
    i.room = 0;
    s.instances.push_back(i);
  };
  instance(3, "table", "Test#table", "Small table", {1.0, 0.5, 0.0}, {1.8, 1.1, 0.75});
  instance(5, "cabinet", "Test#cabinet", "Cabinet", {2.5, 2.0, 0.0}, {3.0, 2.6, 1.2});
  return s;
}

// Triangles of each instance id, as centroids.
std::map<int, std::vector<Eigen::Vector3f>> centroids_by_instance(const TriMesh& m) {
  std::map<int, std::vector<Eigen::Vector3f>> out;
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = m.triangles[t];
    out[m.triangle_instance[t]].push_back((m.positions[tri[0]] + m.positions[tri[1]] + m.positions[tri[2]]) / 3.0f);
  }
  return out;
}

Eigen::AlignedBox3f instance_bounds(const TriMesh& m, int id) {
  Eigen::AlignedBox3f b;
  b.setEmpty();
  for (size_t t = 0; t < m.triangles.size(); ++t)
    if (m.triangle_instance[t] == id)
      for (int k = 0; k < 3; ++k) b.extend(m.positions[m.triangles[t][k]]);
  return b;
}

void expect_box_near(const Eigen::AlignedBox3f& a, const Eigen::AlignedBox3f& b, float tol, const std::string& what) {
  ASSERT_FALSE(a.isEmpty()) << what;
  ASSERT_FALSE(b.isEmpty()) << what;
  EXPECT_LT((a.min() - b.min()).cwiseAbs().maxCoeff(), tol) << what << ": min " << a.min().transpose() << " vs "
                                                            << b.min().transpose();
  EXPECT_LT((a.max() - b.max()).cwiseAbs().maxCoeff(), tol) << what << ": max " << a.max().transpose() << " vs "
                                                            << b.max().transpose();
}

TEST(SceneIo, RoundTripKeepsGeometryInstancesAndTextures) {
  const Scratch dir;
  const Scene original = small_scene();
  save_scene(original, dir.path());
  const fs::path glb = dir.path() / "tiny.glb", json = dir.path() / "tiny.json";
  ASSERT_TRUE(fs::exists(glb));
  ASSERT_TRUE(fs::exists(json));
  const Scene loaded = load_scene(glb, json);

  EXPECT_EQ(loaded.id, "tiny");
  ASSERT_EQ(loaded.mesh.triangle_count(), original.mesh.triangle_count());
  EXPECT_NO_THROW(loaded.mesh.validate("loaded"));

  // Per-instance triangles: same counts, same places (y-up file converted back to z-up).
  const auto want = centroids_by_instance(original.mesh), got = centroids_by_instance(loaded.mesh);
  ASSERT_EQ(got.size(), want.size());
  for (const auto& [id, cs] : want) {
    ASSERT_TRUE(got.count(id)) << "instance " << id << " lost";
    ASSERT_EQ(got.at(id).size(), cs.size()) << "instance " << id;
    for (const auto& c : cs) {
      float best = 1e9f;
      for (const auto& g : got.at(id)) best = std::min(best, (g - c).norm());
      EXPECT_LT(best, 1e-4f) << "instance " << id << " triangle at " << c.transpose();
    }
    expect_box_near(instance_bounds(loaded.mesh, id), instance_bounds(original.mesh, id), 1e-4f,
                    "instance " + std::to_string(id));
  }
  expect_box_near(loaded.mesh.bounds(), original.mesh.bounds(), 1e-4f, "scene bounds");

  // Materials follow their triangles.
  for (size_t t = 0; t < loaded.mesh.triangles.size(); ++t) {
    const Eigen::Vector3f c = (loaded.mesh.positions[loaded.mesh.triangles[t][0]] +
                               loaded.mesh.positions[loaded.mesh.triangles[t][1]] +
                               loaded.mesh.positions[loaded.mesh.triangles[t][2]]) /
                              3.0f;
    const Material& m = loaded.mesh.materials[loaded.mesh.triangle_material[t]];
    if (loaded.mesh.triangle_instance[t] == 3) {
      EXPECT_LT((m.diffuse - Eigen::Vector3f(0.6f, 0.4f, 0.2f)).norm(), 1e-3f);
      EXPECT_FALSE(m.texture);
    }
    if (loaded.mesh.triangle_instance[t] == 5) {
      const Eigen::Vector3f colour = c.z() > 0.92f ? Eigen::Vector3f(0.3f, 0.35f, 0.4f) : Eigen::Vector3f(0.6f, 0.4f, 0.2f);
      EXPECT_LT((m.diffuse - colour).norm(), 1e-3f) << "triangle " << t << " at " << c.transpose();
    }
    if (loaded.mesh.triangle_instance[t] == -1) {
      ASSERT_TRUE(m.texture) << "structure triangle " << t << " lost its texture";
      EXPECT_EQ(m.texture->width, 4);
      EXPECT_EQ(m.texture->height, 2);
      EXPECT_EQ(m.texture->rgb, checker_texture()->rgb);  // PNG is lossless
    }
  }

  // The instance list and scene fields.
  ASSERT_EQ(loaded.instances.size(), original.instances.size());
  for (size_t i = 0; i < original.instances.size(); ++i) {
    const SceneInstance &a = original.instances[i], &b = loaded.instances[i];
    EXPECT_EQ(b.object.id, a.object.id);
    EXPECT_EQ(b.object.category, a.object.category);
    EXPECT_EQ(b.object.model, a.object.model);
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(b.room, a.room);
    EXPECT_LT((b.object.box.min() - a.object.box.min()).norm(), 1e-9);
    EXPECT_LT((b.object.box.max() - a.object.box.max()).norm(), 1e-9);
  }
  ASSERT_EQ(loaded.rooms.size(), 1u);
  EXPECT_EQ(loaded.rooms[0].type, "kitchen");
  EXPECT_LT((loaded.rooms[0].footprint.max() - Eigen::Vector2d(4, 3)).norm(), 1e-9);
  ASSERT_EQ(loaded.lights.size(), original.lights.size());
  for (size_t i = 0; i < loaded.lights.size(); ++i) EXPECT_LT((loaded.lights[i] - original.lights[i]).norm(), 1e-5f);
  EXPECT_DOUBLE_EQ(loaded.ceiling_height, 2.6);
  EXPECT_DOUBLE_EQ(loaded.floor_z, 0.0);
}

TEST(SceneIo, RoundTripRendersTheSameImage) {
  // Rendering checks the parts a bounds comparison cannot see: UV orientation and materials.
  const Scratch dir;
  const Scene original = small_scene();
  save_scene(original, dir.path());
  const Scene loaded = load_scene(dir.path() / "tiny.glb", dir.path() / "tiny.json");
  const auto mesh_a = std::make_shared<TriMesh>(original.mesh), mesh_b = std::make_shared<TriMesh>(loaded.mesh);
  const Renderer ra(mesh_a, original.lights), rb(mesh_b, loaded.lights);
  const CameraModel cam = CameraModel::from_fov(128, 128, 90, 90);
  for (const Pose& pose : {Pose::from_position_yaw({0.3, 1.5, 1.4}, 0.0), Pose::from_position_yaw({0.5, 0.3, 1.0}, 0.6)}) {
    ImageRGB rgb_a, rgb_b;
    InstanceImage ids_a, ids_b;
    ra.render(pose, cam, &rgb_a, nullptr, &ids_a);
    rb.render(pose, cam, &rgb_b, nullptr, &ids_b);
    int id_diff = 0, rgb_diff = 0, seen = 0;
    for (size_t i = 0; i < ids_a.data.size(); ++i) {
      id_diff += ids_a.data[i] != ids_b.data[i];
      seen += ids_a.data[i] >= 0;
      for (int k = 0; k < 3; ++k)
        if (std::abs(rgb_a.data[3 * i + k] - rgb_b.data[3 * i + k]) > 8) {
          ++rgb_diff;
          break;
        }
    }
    const int n = cam.width * cam.height;
    EXPECT_GT(seen, 100) << "the instances are in view";
    EXPECT_LE(id_diff, n / 200);
    EXPECT_LE(rgb_diff, n / 100);
  }
}

void write_bytes(const fs::path& file, size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::ofstream out(file, std::ios::binary);
  for (size_t i = 0; i < n; ++i) out.put(static_cast<char>(rng() & 0xFF));
}

TEST(SceneIo, CorruptMeshNamesTheMeshFile) {
  const Scratch dir;
  const Scene original = small_scene();
  save_scene(original, dir.path());  // a valid JSON ...
  const fs::path glb = dir.path() / "x.glb";
  write_bytes(glb, 5000, 3);  // ... beside random bytes
  try {
    load_scene(glb, dir.path() / "tiny.json");
    FAIL() << "a corrupt mesh loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(glb.string()), std::string::npos) << e.what();
  }
  // A GLB header followed by garbage is just as corrupt.
  {
    std::ofstream out(glb, std::ios::binary | std::ios::trunc);
    out.write("glTF\x02\x00\x00\x00\xff\x00\x00\x00", 12);
    for (int i = 0; i < 500; ++i) out.put(static_cast<char>(i * 37));
  }
  try {
    load_scene(glb, dir.path() / "tiny.json");
    FAIL() << "a truncated GLB loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(glb.string()), std::string::npos) << e.what();
  }
  // A missing mesh file.
  try {
    load_scene(dir.path() / "missing.glb", dir.path() / "tiny.json");
    FAIL() << "a missing mesh loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find((dir.path() / "missing.glb").string()), std::string::npos) << e.what();
  }
}

void expect_json_error(const fs::path& glb, const fs::path& json, const std::string& text) {
  {
    std::ofstream(json) << text;
  }
  try {
    load_scene(glb, json);
    FAIL() << "loaded with instance list: " << text;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(json.string()), std::string::npos) << "message: " << e.what();
  }
}

TEST(SceneIo, BadInstanceListNamesTheJsonFile) {
  const Scratch dir;
  save_scene(small_scene(), dir.path());
  const fs::path glb = dir.path() / "tiny.glb", json = dir.path() / "broken.json";
  expect_json_error(glb, json, R"({"scene_id": "tiny", "up_axis": "y"})");  // no "instances"
  expect_json_error(glb, json,
                    R"({"instances": [{"id": 3, "category": "table",
                        "box": {"min": [1, 1, 1], "max": [0, 2, 2]}}]})");  // empty box (min x > max x)
  expect_json_error(glb, json, R"({"instances": [{"id": 3, "category": "table"}]})");  // no box
  expect_json_error(glb, json, R"({"instances": [{"category": "table", "box": {"min": [0,0,0], "max": [1,1,1]}}]})");
  expect_json_error(glb, json, R"({"instances": [], "up_axis": "x"})");
  expect_json_error(glb, json, "{\"instances\": [");  // not JSON
  try {
    load_scene(glb, dir.path() / "absent.json");
    FAIL() << "loaded without an instance list";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find((dir.path() / "absent.json").string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace qnav::sim

// Furnished apartments: floor plan, walls with doorways, textured floors and ceiling, then
// furniture chosen by room type from the Sweet Home 3D catalogs and placed without overlaps.
#include "qnav/sim/apartment_generator.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "floor_plan.hpp"
#include "furnishing.hpp"
#include "mesh_builder.hpp"
#include "qnav/sim/category_table.hpp"
#include "qnav/error.hpp"

namespace qnav::sim {

std::filesystem::path default_textures_jar() {
  const std::filesystem::path jar = "/usr/share/sweethome3d/sweethome3d.jar";
  return std::filesystem::exists(jar) ? jar : std::filesystem::path();
}

namespace {

constexpr const char* kTextureDir = "com/eteks/sweethome3d/io/resources/textures/";

std::shared_ptr<const Texture> jar_texture(const std::filesystem::path& jar, const std::string& name) {
  if (jar.empty()) return nullptr;
  return FurnitureCatalog::load_texture(jar, kTextureDir + name);
}

// Room types by size: the largest room is the living room, the smallest the bathroom, then
// kitchen, bedrooms and offices in between.
std::vector<std::string> assign_room_types(const std::vector<Eigen::AlignedBox2d>& rooms, std::mt19937_64& rng) {
  std::vector<int> order(rooms.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return rooms[a].volume() > rooms[b].volume(); });
  std::vector<std::string> types(rooms.size());
  std::vector<std::string> middle = {"kitchen", "bedroom", "office", "bedroom", "office", "bedroom"};
  std::shuffle(middle.begin() + 1, middle.end(), rng);
  for (size_t k = 0; k < order.size(); ++k) {
    if (k == 0) types[order[k]] = "living room";
    else if (k == order.size() - 1) types[order[k]] = "bathroom";
    else types[order[k]] = middle[(k - 1) % middle.size()];
  }
  return types;
}

// One wall line as boxes: solid pieces between doorways and lintels above them.
void add_wall(TriMesh& mesh, const WallLine& w, const std::vector<Doorway>& doors, double height, double thickness,
              int material) {
  std::vector<std::pair<double, double>> gaps;  // [from, to] along the wall, door height
  double door_h = height;
  for (const auto& d : doors) {
    if (d.along_x != w.along_x) continue;
    const double across = w.along_x ? d.center.y() : d.center.x();
    const double along = w.along_x ? d.center.x() : d.center.y();
    if (std::abs(across - w.coord) > 1e-6 || along < w.from || along > w.to) continue;
    gaps.emplace_back(along - 0.5 * d.width, along + 0.5 * d.width);
    door_h = d.height;
  }
  std::sort(gaps.begin(), gaps.end());
  const float t = static_cast<float>(0.5 * thickness);
  auto box = [&](double a, double b, double z0, double z1) {
    if (b - a < 1e-4 || z1 - z0 < 1e-4) return;
    // Extend the ends by half a thickness so perpendicular walls meet without cracks.
    const double a_ext = a <= w.from + 1e-9 ? a - t : a, b_ext = b >= w.to - 1e-9 ? b + t : b;
    Eigen::Vector3f lo, hi;
    if (w.along_x) {
      lo = Eigen::Vector3f(static_cast<float>(a_ext), static_cast<float>(w.coord) - t, static_cast<float>(z0));
      hi = Eigen::Vector3f(static_cast<float>(b_ext), static_cast<float>(w.coord) + t, static_cast<float>(z1));
    } else {
      lo = Eigen::Vector3f(static_cast<float>(w.coord) - t, static_cast<float>(a_ext), static_cast<float>(z0));
      hi = Eigen::Vector3f(static_cast<float>(w.coord) + t, static_cast<float>(b_ext), static_cast<float>(z1));
    }
    add_box(mesh, lo, hi, material, 1.5f);
  };
  double cursor = w.from;
  for (const auto& [g0, g1] : gaps) {
    box(cursor, g0, 0.0, height);
    box(g0, g1, door_h, height);  // lintel
    cursor = g1;
  }
  box(cursor, w.to, 0.0, height);
}

}  // namespace

Scene build_apartment(const std::string& scene_id, std::uint64_t seed, const ApartmentOptions& o,
                      const FurnitureCatalog& catalog, const std::filesystem::path& jar) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 0x5EEDull);
  const FloorPlan plan = make_floor_plan(o, rng);
  Scene scene;
  scene.id = scene_id;
  scene.ceiling_height = plan.ceiling;
  scene.doorways = plan.doorways;
  const std::vector<std::string> types = assign_room_types(plan.rooms, rng);
  const double half_wall = 0.5 * o.wall_thickness;
  for (size_t i = 0; i < plan.rooms.size(); ++i) {
    Room r;
    r.type = types[i];
    r.footprint = Eigen::AlignedBox2d(plan.rooms[i].min() + Eigen::Vector2d::Constant(half_wall),
                                      plan.rooms[i].max() - Eigen::Vector2d::Constant(half_wall));
    scene.rooms.push_back(r);
    const Eigen::Vector2d c = r.footprint.center();
    scene.lights.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()),
                              static_cast<float>(plan.ceiling - 0.3));
  }

  // Structure: walls (one texture per scene), a floor per room textured by type, a ceiling.
  static const char* const kWallTextures[] = {"roughcast.jpg", "smallWhiteBricks.jpg", "wallBeigeTile.jpg",
                                              "marbleWall.jpg"};
  const std::string wall_tex = kWallTextures[std::uniform_int_distribution<int>(0, 3)(rng)];
  TriMesh& mesh = scene.mesh;
  const int wall_mat = add_material(mesh, "wall", Eigen::Vector3f(0.85f, 0.83f, 0.78f), jar_texture(jar, wall_tex));
  for (const auto& w : plan.walls) add_wall(mesh, w, plan.doorways, plan.ceiling, o.wall_thickness, wall_mat);
  for (const auto& room : scene.rooms) {
    const std::string tex = room_type(room.type).floor_texture;
    const int floor_mat = add_material(mesh, "floor " + tex, Eigen::Vector3f(0.6f, 0.5f, 0.4f), jar_texture(jar, tex));
    const Eigen::Vector2f lo = (room.footprint.min() - Eigen::Vector2d::Constant(half_wall)).cast<float>();
    const Eigen::Vector2f hi = (room.footprint.max() + Eigen::Vector2d::Constant(half_wall)).cast<float>();
    add_horizontal_quad(mesh, lo, hi, 0.0f, true, floor_mat, 1.0f);
  }
  const int ceiling_mat = add_material(mesh, "ceiling", Eigen::Vector3f(0.93f, 0.93f, 0.9f), nullptr);
  const float t = static_cast<float>(o.wall_thickness);
  add_horizontal_quad(mesh, plan.outline.min().cast<float>() - Eigen::Vector2f::Constant(t),
                      plan.outline.max().cast<float>() + Eigen::Vector2f::Constant(t), static_cast<float>(plan.ceiling),
                      false, ceiling_mat, 2.0f);

  furnish(scene, o, catalog, rng);
  scene.mesh.validate("apartment " + scene_id);
  return scene;
}

}  // namespace qnav::sim

// Apartment generation with the Debian furniture catalogs: rooms, area, doorways, ceiling, reachability, furniture placement, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <queue>
#include <set>

#include "qnav/sim/apartment_generator.hpp"
#include "qnav/sim/renderer.hpp"

namespace qnav::sim {
namespace {

const FurnitureCatalog& catalog() {
  static const FurnitureCatalog c = FurnitureCatalog::load(FurnitureCatalog::default_files());
  return c;
}

const ApartmentOptions kOptions{};
const std::uint64_t kSeeds[] = {900000, 900001, 900002};

// Each seed's apartment, built once per process.
const Scene& apartment(std::uint64_t seed) {
  static std::map<std::uint64_t, std::unique_ptr<Scene>> built;
  auto& s = built[seed];
  if (!s)
    s = std::make_unique<Scene>(
        build_apartment("apartment_" + std::to_string(seed), seed, kOptions, catalog(), default_textures_jar()));
  return *s;
}

// Its renderer (the BVH build costs about a second), also built once.
const Renderer& renderer_of(std::uint64_t seed) {
  static std::map<std::uint64_t, std::unique_ptr<Renderer>> built;
  auto& r = built[seed];
  if (!r) {
    const Scene& s = apartment(seed);
    r = std::make_unique<Renderer>(std::shared_ptr<const TriMesh>(std::shared_ptr<const Scene>(), &s.mesh),
                                   std::vector<Eigen::Vector3f>{});
  }
  return *r;
}

// The rectangle a room's footprint occupies up to the wall centre lines (half a wall thicker).
Eigen::AlignedBox2d to_wall_centres(const Room& r) {
  const Eigen::Vector2d h = Eigen::Vector2d::Constant(0.5 * kOptions.wall_thickness);
  return Eigen::AlignedBox2d(r.footprint.min() - h, r.footprint.max() + h);
}

double overlap_area(const Eigen::AlignedBox2d& a, const Eigen::AlignedBox2d& b) {
  const Eigen::Vector2d lo = a.min().cwiseMax(b.min()), hi = a.max().cwiseMin(b.max());
  return (hi - lo).cwiseMax(0.0).prod();
}

class Apartment : public ::testing::TestWithParam<std::uint64_t> {
 protected:
  static void SetUpTestSuite() { ASSERT_FALSE(FurnitureCatalog::default_files().empty()) << "sweethome3d-furniture missing"; }
  const Scene& scene() const { return apartment(GetParam()); }
};

TEST_P(Apartment, RoomsAndFloorArea) {
  const Scene& s = scene();
  ASSERT_GE(s.rooms.size(), 3u);
  ASSERT_LE(s.rooms.size(), 8u);
  // Grown to the wall centre lines the rooms tile the apartment's rectangle: no overlaps, and
  // their areas add up to the rectangle's, which lies in [40, 150] m^2.
  double outline_sum = 0, footprint_sum = 0, wall_share = 0;
  Eigen::AlignedBox2d outline;
  outline.setEmpty();
  for (size_t i = 0; i < s.rooms.size(); ++i) {
    const Room& r = s.rooms[i];
    ASSERT_FALSE(r.footprint.isEmpty());
    EXPECT_FALSE(r.type.empty());
    const Eigen::AlignedBox2d g = to_wall_centres(r);
    outline_sum += g.volume();
    footprint_sum += r.footprint.volume();
    wall_share += g.volume() - r.footprint.volume();  // half the wall around this room
    outline.extend(g);
    for (size_t j = 0; j < i; ++j) EXPECT_LT(overlap_area(g, to_wall_centres(s.rooms[j])), 1e-9) << i << " and " << j;
    EXPECT_GE(r.footprint.sizes().minCoeff(), kOptions.min_room_side - kOptions.wall_thickness - 1e-9);
  }
  EXPECT_NEAR(outline_sum, outline.volume(), 1e-6) << "rooms leave a gap in the apartment";
  EXPECT_GE(outline_sum, kOptions.min_area - 1e-9);
  EXPECT_LE(outline_sum, kOptions.max_area + 1e-9);
  // The inner floor area is the apartment minus the walls' share: perimeter of each room times half a wall.
  double perimeter_slack = 0;
  for (const Room& r : s.rooms) {
    const Eigen::Vector2d f = r.footprint.sizes();
    const double t = kOptions.wall_thickness;
    perimeter_slack += (f.x() + t) * (f.y() + t) - f.x() * f.y();
  }
  EXPECT_NEAR(wall_share, perimeter_slack, 1e-6);
  EXPECT_GE(footprint_sum, kOptions.min_area - perimeter_slack - 1e-9);
  EXPECT_LE(footprint_sum, kOptions.max_area);
  EXPECT_LT(perimeter_slack, 0.15 * outline_sum) << "walls take an implausible share of the floor";
}

TEST_P(Apartment, CeilingHeight) {
  const Scene& s = scene();
  EXPECT_GE(s.ceiling_height, kOptions.min_ceiling);
  EXPECT_LE(s.ceiling_height, kOptions.max_ceiling);
  // The geometry agrees: floor at 0, ceiling at ceiling_height, nothing above it.
  const Eigen::AlignedBox3d b = s.bounds();
  EXPECT_NEAR(b.min().z(), s.floor_z, 1e-4);
  EXPECT_NEAR(b.max().z(), s.ceiling_height, 1e-4);
  const Renderer& renderer = renderer_of(GetParam());
  for (const Room& r : s.rooms) {
    // Looking straight up from a point near each room's wall (lamps hang over the middle).
    const Eigen::Vector2d p = r.footprint.min() + Eigen::Vector2d(0.05, 0.05);
    const float up = renderer.cast(Eigen::Vector3f(static_cast<float>(p.x()), static_cast<float>(p.y()), 1.0f),
                                   Eigen::Vector3f::UnitZ(), 10.0f);
    EXPECT_LE(up, s.ceiling_height - 1.0 + 1e-3);
    const float down = renderer.cast(Eigen::Vector3f(static_cast<float>(p.x()), static_cast<float>(p.y()), 1.0f),
                                     -Eigen::Vector3f::UnitZ(), 10.0f);
    EXPECT_LE(down, 1.0 + 1e-3);
  }
}

TEST_P(Apartment, DoorwaysAreWideHighOpenAndConnectEveryRoom) {
  const Scene& s = scene();
  ASSERT_GE(s.doorways.size(), s.rooms.size() - 1);
  const Renderer& renderer = renderer_of(GetParam());
  std::vector<std::vector<int>> adjacent(s.rooms.size());
  const double half_wall = 0.5 * kOptions.wall_thickness;
  for (size_t k = 0; k < s.doorways.size(); ++k) {
    const Doorway& d = s.doorways[k];
    EXPECT_GE(d.width, 0.9) << "doorway " << k;
    EXPECT_GE(d.height, 2.1) << "doorway " << k;
    ASSERT_GE(d.room_a, 0);
    ASSERT_GE(d.room_b, 0);
    ASSERT_LT(d.room_a, static_cast<int>(s.rooms.size()));
    ASSERT_LT(d.room_b, static_cast<int>(s.rooms.size()));
    ASSERT_NE(d.room_a, d.room_b);
    // The doorway sits in the wall between its two rooms.
    for (int room : {d.room_a, d.room_b})
      EXPECT_LE(s.rooms[room].footprint.exteriorDistance(d.center), half_wall + 1e-6) << "doorway " << k;
    adjacent[d.room_a].push_back(d.room_b);
    adjacent[d.room_b].push_back(d.room_a);

    // The geometry has the opening: straight through the wall inside the doorway, blocked
    // beside it and above it.
    const Eigen::Vector3d along = d.along_x ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d across = d.along_x ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d c(d.center.x(), d.center.y(), s.floor_z);
    auto through = [&](double offset, double z) {
      const Eigen::Vector3d p = c + offset * along + Eigen::Vector3d(0, 0, z);
      return !renderer.occluded((p - 0.3 * across).cast<float>(), (p + 0.3 * across).cast<float>());
    };
    for (double offset : {-0.5 * d.width + 0.03, 0.0, 0.5 * d.width - 0.03})
      for (double z : {0.05, 1.0, d.height - 0.03})
        EXPECT_TRUE(through(offset, z)) << "doorway " << k << " is blocked at offset " << offset << ", height " << z;
    for (double offset : {-0.5 * d.width - 0.05, 0.5 * d.width + 0.05})
      EXPECT_FALSE(through(offset, 1.0)) << "doorway " << k << " is wider than recorded (offset " << offset << ")";
    EXPECT_FALSE(through(0.0, d.height + 0.05)) << "doorway " << k << " has no lintel";
  }
  // Every room is reachable from room 0 through doorways.
  std::vector<bool> seen(s.rooms.size(), false);
  std::queue<int> open;
  open.push(0);
  seen[0] = true;
  while (!open.empty()) {
    const int r = open.front();
    open.pop();
    for (int n : adjacent[r])
      if (!seen[n]) {
        seen[n] = true;
        open.push(n);
      }
  }
  for (size_t r = 0; r < s.rooms.size(); ++r) EXPECT_TRUE(seen[r]) << "room " << r << " (" << s.rooms[r].type << ") is cut off";
}

TEST_P(Apartment, FurnitureStaysInItsRoomWithoutOverlaps) {
  const Scene& s = scene();
  ASSERT_GE(s.instances.size(), 2 * s.rooms.size()) << "rooms are barely furnished";
  std::map<std::string, int> per_category;
  for (size_t i = 0; i < s.instances.size(); ++i) {
    const SceneInstance& inst = s.instances[i];
    EXPECT_EQ(inst.object.id, static_cast<int>(i));
    ASSERT_GE(inst.room, 0);
    ASSERT_LT(inst.room, static_cast<int>(s.rooms.size()));
    ASSERT_FALSE(inst.object.box.isEmpty());
    ++per_category[inst.object.category];
    const Eigen::AlignedBox2d& f = s.rooms[inst.room].footprint;
    const Eigen::Vector3d lo = inst.object.box.min(), hi = inst.object.box.max();
    EXPECT_GE(lo.x(), f.min().x() - 0.02) << inst.name << " sticks out of room " << inst.room;
    EXPECT_GE(lo.y(), f.min().y() - 0.02) << inst.name << " sticks out of room " << inst.room;
    EXPECT_LE(hi.x(), f.max().x() + 0.02) << inst.name << " sticks out of room " << inst.room;
    EXPECT_LE(hi.y(), f.max().y() + 0.02) << inst.name << " sticks out of room " << inst.room;
    EXPECT_GE(lo.z(), s.floor_z - 0.01) << inst.name;
    EXPECT_LE(hi.z(), s.ceiling_height + 0.01) << inst.name;
  }
  // No two boxes interpenetrate by more than 1 cm on all three axes, unless one rests on the other.
  for (size_t i = 0; i < s.instances.size(); ++i)
    for (size_t j = 0; j < i; ++j) {
      const Eigen::AlignedBox3d &a = s.instances[i].object.box, &b = s.instances[j].object.box;
      const Eigen::Vector3d depth = a.max().cwiseMin(b.max()) - a.min().cwiseMax(b.min());
      if ((depth.array() <= 0.01).any()) continue;
      const bool rests = std::abs(a.min().z() - b.max().z()) <= 0.01 || std::abs(b.min().z() - a.max().z()) <= 0.01;
      EXPECT_TRUE(rests) << s.instances[i].name << " (" << s.instances[i].object.category << ") and "
                         << s.instances[j].name << " (" << s.instances[j].object.category << ") overlap by "
                         << depth.transpose();
    }
  // Distractors: some category appears more than once.
  int most = 0;
  for (const auto& [cat, n] : per_category) most = std::max(most, n);
  EXPECT_GE(most, 2);
}

TEST_P(Apartment, MeshTrianglesBelongToTheirInstances) {
  const Scene& s = scene();
  EXPECT_NO_THROW(s.mesh.validate("apartment"));
  std::vector<Eigen::AlignedBox3d> bounds(s.instances.size());
  for (auto& b : bounds) b.setEmpty();
  for (size_t t = 0; t < s.mesh.triangles.size(); ++t) {
    const int id = s.mesh.triangle_instance[t];
    ASSERT_GE(id, -1);
    ASSERT_LT(id, static_cast<int>(s.instances.size()));
    if (id < 0) continue;
    for (int k = 0; k < 3; ++k) bounds[id].extend(s.mesh.positions[s.mesh.triangles[t][k]].cast<double>());
  }
  for (size_t i = 0; i < s.instances.size(); ++i) {
    ASSERT_FALSE(bounds[i].isEmpty()) << "instance " << i << " has no triangles";
    EXPECT_LT((bounds[i].min() - s.instances[i].object.box.min()).cwiseAbs().maxCoeff(), 1e-4) << s.instances[i].name;
    EXPECT_LT((bounds[i].max() - s.instances[i].object.box.max()).cwiseAbs().maxCoeff(), 1e-4) << s.instances[i].name;
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, Apartment, ::testing::ValuesIn(kSeeds));

TEST(ApartmentDeterminism, SameSeedSameSceneOtherSeedOtherScene) {
  ASSERT_FALSE(FurnitureCatalog::default_files().empty());
  const Scene& a = apartment(kSeeds[0]);
  const Scene again = build_apartment("again", kSeeds[0], kOptions, catalog(), default_textures_jar());
  EXPECT_EQ(again.mesh.triangle_count(), a.mesh.triangle_count());
  ASSERT_EQ(again.instances.size(), a.instances.size());
  for (size_t i = 0; i < a.instances.size(); ++i) {
    EXPECT_EQ(again.instances[i].object.box.min(), a.instances[i].object.box.min()) << i;
    EXPECT_EQ(again.instances[i].object.box.max(), a.instances[i].object.box.max()) << i;
    EXPECT_EQ(again.instances[i].object.model, a.instances[i].object.model) << i;
  }
  EXPECT_EQ(again.ceiling_height, a.ceiling_height);
  // Other seeds: other scenes.
  auto same = [](const Scene& x, const Scene& y) {
    if (x.mesh.triangle_count() != y.mesh.triangle_count() || x.instances.size() != y.instances.size() ||
        x.rooms.size() != y.rooms.size())
      return false;
    for (size_t i = 0; i < x.instances.size(); ++i)
      if (!x.instances[i].object.box.isApprox(y.instances[i].object.box)) return false;
    return true;
  };
  const Scene& other = apartment(kSeeds[1]);
  EXPECT_FALSE(same(a, other));
  EXPECT_FALSE(same(a, apartment(kSeeds[2])));
  EXPECT_FALSE(same(other, apartment(kSeeds[2])));
  EXPECT_NE(a.ceiling_height, other.ceiling_height);
}

}  // namespace
}  // namespace qnav::sim

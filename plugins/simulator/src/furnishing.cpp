#include "furnishing.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "qnav/sim/category_table.hpp"

namespace qnav::sim {

namespace {

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo >= hi ? lo : std::uniform_real_distribution<double>(lo, hi)(rng);
}

using CategoryTable = std::map<std::string, std::vector<const CatalogEntry*>>;

// Catalog entries by qnav category (category_table.hpp); rebuilt per scene, it takes ~1 ms.
CategoryTable by_category(const FurnitureCatalog& catalog) {
  CategoryTable table;
  for (const auto& e : catalog.entries()) {
    const std::string c = normalize_category(e);
    if (!c.empty() && e.width > 0.02 && e.depth > 0.02 && e.height > 0.02) table[c].push_back(&e);
  }
  return table;
}

struct Placer {
  Scene& scene;
  const FurnitureCatalog& catalog;
  const CategoryTable& table;
  std::mt19937_64& rng;
  std::vector<Eigen::AlignedBox3d> taken;  // placed boxes and doorway clearances, all rooms

  // Keeps doorways passable: no floor furniture within 0.9 m of a doorway on either side.
  void block_doorways() {
    for (const auto& d : scene.doorways) {
      const double half_w = 0.5 * d.width + 0.15, reach = 0.9;
      Eigen::Vector3d lo, hi;
      if (d.along_x) {
        lo = {d.center.x() - half_w, d.center.y() - reach, 0.0};
        hi = {d.center.x() + half_w, d.center.y() + reach, d.height};
      } else {
        lo = {d.center.x() - reach, d.center.y() - half_w, 0.0};
        hi = {d.center.x() + reach, d.center.y() + half_w, d.height};
      }
      taken.emplace_back(lo, hi);
    }
  }

  bool free(const Eigen::AlignedBox3d& box, double margin) const {
    const Eigen::AlignedBox3d grown(box.min() - Eigen::Vector3d::Constant(margin),
                                    box.max() + Eigen::Vector3d::Constant(margin));
    for (const auto& t : taken)
      if (grown.intersects(t) && !grown.intersection(t).isEmpty() &&
          (grown.intersection(t).sizes().array() > 1e-9).all())
        return false;
    return true;
  }

  // The box a model occupies at (x, y, z) turned by `quarter` quarter turns.
  static Eigen::AlignedBox3d footprint(const CatalogEntry& e, const Eigen::Vector3d& at, int quarter) {
    const bool swap = quarter % 2 == 1;
    const double hx = 0.5 * (swap ? e.depth : e.width), hy = 0.5 * (swap ? e.width : e.depth);
    return Eigen::AlignedBox3d(Eigen::Vector3d(at.x() - hx, at.y() - hy, at.z()),
                               Eigen::Vector3d(at.x() + hx, at.y() + hy, at.z() + e.height));
  }

  int place(const CatalogEntry& e, const std::string& category, const Eigen::Vector3d& at, int quarter, int room) {
    const auto model = catalog.load_model(e);
    const Eigen::Affine3f pose = Eigen::Translation3f(at.cast<float>()) *
                                 Eigen::AngleAxisf(static_cast<float>(quarter * M_PI / 2), Eigen::Vector3f::UnitZ());
    SceneInstance inst;
    inst.object.id = static_cast<int>(scene.instances.size());
    inst.object.category = category;
    inst.object.model = e.id;
    inst.name = e.name;
    inst.room = room;
    // The exact box of the placed triangles (quarter turns keep it tight).
    Eigen::AlignedBox3d box;
    box.setEmpty();
    for (const auto& p : model->positions) box.extend((pose * p).cast<double>());
    inst.object.box = box;
    scene.mesh.append(*model, pose, inst.object.id);
    scene.instances.push_back(inst);
    taken.push_back(box);
    return inst.object.id;
  }

  const CatalogEntry* pick_model(const std::string& category, const Eigen::Vector2d& room_size, double max_height,
                                 const CatalogEntry* previous) {
    const auto it = table.find(category);
    if (it == table.end()) return nullptr;
    // Sometimes the same model again (a set of chairs), otherwise any model that fits.
    if (previous && uniform(rng, 0, 1) < 0.5) return previous;
    std::vector<const CatalogEntry*> fits;
    for (const auto* e : it->second)
      if (std::max(e->width, e->depth) < std::min(room_size.x(), room_size.y()) - 0.6 && e->height + e->elevation < max_height)
        fits.push_back(e);
    if (fits.empty()) return nullptr;
    return fits[std::uniform_int_distribution<size_t>(0, fits.size() - 1)(rng)];
  }

  // Wall-backed: quarter turn so that the front (-y in the model) faces into the room.
  bool place_against_wall(const CatalogEntry& e, const std::string& cat, int room_index, double elevation) {
    const Eigen::AlignedBox2d& r = scene.rooms[room_index].footprint;
    for (int attempt = 0; attempt < 25; ++attempt) {
      const int side = std::uniform_int_distribution<int>(0, 3)(rng);  // 0: +y wall, 1: -x, 2: -y, 3: +x
      const int quarter = side;  // +y wall: front -y (0 turns); -x wall: front +x (1 turn); ...
      const bool swap = quarter % 2 == 1;
      const double hx = 0.5 * (swap ? e.depth : e.width), hy = 0.5 * (swap ? e.width : e.depth);
      Eigen::Vector3d at(0, 0, elevation);
      if (side == 0 || side == 2) {
        at.x() = uniform(rng, r.min().x() + hx, r.max().x() - hx);
        at.y() = side == 0 ? r.max().y() - hy - 0.01 : r.min().y() + hy + 0.01;
      } else {
        at.y() = uniform(rng, r.min().y() + hy, r.max().y() - hy);
        at.x() = side == 3 ? r.max().x() - hx - 0.01 : r.min().x() + hx + 0.01;
      }
      if (at.x() - hx < r.min().x() - 1e-6 || at.x() + hx > r.max().x() + 1e-6 || at.y() - hy < r.min().y() - 1e-6 ||
          at.y() + hy > r.max().y() + 1e-6)
        continue;
      if (!free(footprint(e, at, quarter), 0.03)) continue;
      place(e, cat, at, quarter, room_index);
      return true;
    }
    return false;
  }

  bool place_free_standing(const CatalogEntry& e, const std::string& cat, int room_index) {
    const Eigen::AlignedBox2d& r = scene.rooms[room_index].footprint;
    for (int attempt = 0; attempt < 25; ++attempt) {
      const int quarter = std::uniform_int_distribution<int>(0, 3)(rng);
      const bool swap = quarter % 2 == 1;
      const double hx = 0.5 * (swap ? e.depth : e.width) + 0.05, hy = 0.5 * (swap ? e.width : e.depth) + 0.05;
      const Eigen::Vector3d at(uniform(rng, r.min().x() + hx, r.max().x() - hx),
                               uniform(rng, r.min().y() + hy, r.max().y() - hy), e.elevation);
      if (!r.contains(Eigen::Vector2d(at.x(), at.y()))) continue;
      if (!free(footprint(e, at, quarter), 0.08)) continue;
      place(e, cat, at, quarter, room_index);
      return true;
    }
    return false;
  }

  bool place_hanging(const CatalogEntry& e, const std::string& cat, int room_index) {
    const Eigen::AlignedBox2d& r = scene.rooms[room_index].footprint;
    const double z = scene.ceiling_height - e.height - uniform(rng, 0.0, 0.1);
    if (z < 1.3) return false;  // hangs too low to fly under or beside sensibly
    for (int attempt = 0; attempt < 15; ++attempt) {
      const Eigen::Vector3d at(uniform(rng, r.min().x() + e.width, r.max().x() - e.width),
                               uniform(rng, r.min().y() + e.depth, r.max().y() - e.depth), z);
      if (!free(footprint(e, at, 0), 0.1)) continue;
      place(e, cat, at, 0, room_index);
      return true;
    }
    return false;
  }

  // Small objects on the tops of tables, desks, cabinets and shelves.
  void place_on_tops(const ApartmentOptions& o) {
    static const std::vector<std::string> supports = {"table", "desk", "cabinet", "nightstand", "bookcase"};
    static const std::vector<std::string> smalls = {"vase", "lamp", "computer", "clock", "plant", "coffee machine"};
    const size_t n = scene.instances.size();
    for (size_t i = 0; i < n; ++i) {
      const SceneInstance support = scene.instances[i];
      if (std::find(supports.begin(), supports.end(), support.object.category) == supports.end()) continue;
      if (support.object.box.max().z() > 1.6 || uniform(rng, 0, 1) > o.on_top_probability) continue;
      const Eigen::Vector3d lo = support.object.box.min(), hi = support.object.box.max();
      const std::string cat = smalls[std::uniform_int_distribution<size_t>(0, smalls.size() - 1)(rng)];
      const auto it = table.find(cat);
      if (it == table.end()) continue;
      std::vector<const CatalogEntry*> fits;
      for (const auto* e : it->second)
        if (e->width < 0.8 * (hi.x() - lo.x()) && e->depth < 0.8 * (hi.y() - lo.y()) && e->height < 0.7 &&
            e->elevation < 0.01)
          fits.push_back(e);
      if (fits.empty()) continue;
      const CatalogEntry& e = *fits[std::uniform_int_distribution<size_t>(0, fits.size() - 1)(rng)];
      const Eigen::Vector3d at(uniform(rng, lo.x() + 0.5 * e.width, hi.x() - 0.5 * e.width),
                               uniform(rng, lo.y() + 0.5 * e.depth, hi.y() - 0.5 * e.depth), hi.z() + 0.002);
      // Only the support may touch it; other neighbours must stay clear.
      taken.erase(taken.begin() + static_cast<long>(index_of_box(support.object.box)));
      const bool ok = free(footprint(e, at, 0), 0.01);
      taken.push_back(support.object.box);
      if (ok) place(e, cat, at, 0, support.room);
    }
  }

  size_t index_of_box(const Eigen::AlignedBox3d& b) const {
    for (size_t i = 0; i < taken.size(); ++i)
      if (taken[i].min() == b.min() && taken[i].max() == b.max()) return i;
    return taken.size() - 1;
  }
};

}  // namespace

void furnish(Scene& scene, const ApartmentOptions& o, const FurnitureCatalog& catalog, std::mt19937_64& rng) {
  const CategoryTable table = by_category(catalog);
  Placer placer{scene, catalog, table, rng, {}};
  placer.block_doorways();
  for (size_t ri = 0; ri < scene.rooms.size(); ++ri) {
    const Room& room = scene.rooms[ri];
    const Eigen::Vector2d size = room.footprint.sizes();
    for (const RoomItem& item : room_type(room.type).items) {
      const CategoryRule* rule = rule_of(item.category);
      if (!rule || rule->placement == Placement::on_top) continue;  // tops come after the supports
      if (rule->placement == Placement::hanging && uniform(rng, 0, 1) > o.hanging_probability) continue;
      const int count = std::uniform_int_distribution<int>(item.min_count, item.max_count)(rng);
      const CatalogEntry* previous = nullptr;
      for (int k = 0; k < count; ++k) {
        const CatalogEntry* e = placer.pick_model(item.category, size, scene.ceiling_height - 0.2, previous);
        if (!e) break;
        previous = e;
        bool ok = false;
        switch (rule->placement) {
          case Placement::against_wall: ok = placer.place_against_wall(*e, item.category, static_cast<int>(ri), e->elevation); break;
          case Placement::free_standing: ok = placer.place_free_standing(*e, item.category, static_cast<int>(ri)); break;
          case Placement::hanging: ok = placer.place_hanging(*e, item.category, static_cast<int>(ri)); break;
          case Placement::on_top: break;
        }
        (void)ok;  // a room too full for one more piece simply goes without it
      }
    }
    // An obstacle at flying height on a wall: a low shelf hung at 1.2-1.7 m.
    if (uniform(rng, 0, 1) < o.hanging_probability) {
      const auto it = table.find("bookcase");
      if (it != table.end()) {
        std::vector<const CatalogEntry*> shelves;
        for (const auto* e : it->second)
          if (e->height < 0.6 && e->depth < 0.45 && e->width < size.x() - 0.6) shelves.push_back(e);
        if (!shelves.empty()) {
          const CatalogEntry& e = *shelves[std::uniform_int_distribution<size_t>(0, shelves.size() - 1)(rng)];
          placer.place_against_wall(e, "bookcase", static_cast<int>(ri), uniform(rng, 1.2, 1.7));
        }
      }
    }
  }
  placer.place_on_tops(o);
}

}  // namespace qnav::sim

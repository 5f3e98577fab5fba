#pragma once
// The one table that turns a Sweet Home 3D catalog entry (name, category, tags) into a qnav
// object category, and says which room types use it and how. Documented in docs/simulator.md.
#include <string>
#include <vector>

#include "qnav/sim/furniture_catalog.hpp"

namespace qnav::sim {

// How a category is placed in a room.
enum class Placement {
  against_wall,   // back to a wall, front into the room (beds, wardrobes, sofas, fridges)
  free_standing,  // anywhere on the floor (tables, chairs, plants)
  on_top,         // on a table, desk or shelf top (vases, lamps, laptops)
  hanging,        // from the ceiling, at flying height (pendant lamps, chandeliers)
};

struct CategoryRule {
  std::string category;                // qnav category, e.g. "chair"
  std::vector<std::string> keywords;   // matched as whole words in the lower-cased name, then the tags
  Placement placement = Placement::free_standing;
  bool goal = true;                    // may be an episode goal (flat rugs and tiny items may not)
};

// The rules, in match order (the first rule with a matching keyword wins).
const std::vector<CategoryRule>& category_rules();
// The qnav category of a catalog entry, or "" for entries a furnished apartment never uses
// (doors and windows, exterior items, vehicles, staircases, people).
std::string normalize_category(const CatalogEntry& entry);
const CategoryRule* rule_of(const std::string& category);

// What a room type holds: category and how many (min..max) of it.
struct RoomItem {
  std::string category;
  int min_count = 0, max_count = 1;
};
struct RoomType {
  std::string name;  // "living room", "bedroom", "kitchen", "bathroom", "office"
  std::vector<RoomItem> items;
  std::string floor_texture;  // texture file name in sweethome3d.jar
};
const std::vector<RoomType>& room_types();
const RoomType& room_type(const std::string& name);

}  // namespace qnav::sim

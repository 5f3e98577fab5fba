// Category normalisation and room contents for furnished apartments.
#include "qnav/sim/category_table.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>

#include "qnav/error.hpp"

namespace qnav::sim {

const std::vector<CategoryRule>& category_rules() {
  using P = Placement;
  // Order matters: "coffee table" must reach "table" only after "coffee machine" went to
  // "kitchen appliance"; "bedside table" is a cabinet-like nightstand, matched before "table".
  static const std::vector<CategoryRule> rules = {
      {"rug", {"rug", "carpet", "bathmat", "doormat", "mat"}, P::free_standing, false},
      {"pendant lamp", {"ceiling lamp", "chandelier", "pendant", "hanging light", "ceiling fan"}, P::hanging, true},
      {"lamp", {"lamp", "lantern", "light"}, P::on_top, true},
      {"nightstand", {"bedside table", "nightstand"}, P::against_wall, true},
      {"bed", {"bed", "futon", "crib", "day bed"}, P::against_wall, true},
      {"sofa", {"sofa", "couch"}, P::against_wall, true},
      {"armchair", {"armchair", "puff", "ottoman"}, P::free_standing, true},
      {"chair", {"chair", "stool", "seat", "bench"}, P::free_standing, true},
      {"desk", {"desk"}, P::against_wall, true},
      {"table", {"table", "island"}, P::free_standing, true},
      {"bookcase", {"bookcase", "shelves", "shelf", "bookshelf"}, P::against_wall, true},
      {"wardrobe", {"wardrobe", "closet", "clothes rack"}, P::against_wall, true},
      {"cabinet", {"cabinet", "cupboard", "dresser", "drawers", "chest", "sideboard", "vanity", "safe", "locker"},
       P::against_wall, true},
      {"refrigerator", {"fridge", "refrigerator", "freezer"}, P::against_wall, true},
      {"oven", {"oven", "cooker", "stove", "cooktop"}, P::against_wall, true},
      {"washing machine", {"washing machine", "dryer machine", "dishwasher"}, P::against_wall, true},
      {"sink", {"sink", "basin", "washbasin", "lavatory"}, P::against_wall, true},
      {"toilet", {"toilet", "toilets", "urinal", "bidet"}, P::against_wall, true},
      {"bathtub", {"bath", "bathtub", "shower stall", "jacuzzi"}, P::against_wall, true},
      {"tv", {"tv", "television"}, P::on_top, true},
      {"piano", {"piano"}, P::against_wall, true},
      {"plant", {"plant", "ficus", "bamboo", "bonsai", "cactus", "orchids", "flowers", "palm"}, P::free_standing, true},
      {"computer", {"laptop", "imac", "ibook", "computer", "monitor"}, P::on_top, true},
      {"vase", {"vase", "bowl", "pot"}, P::on_top, true},
      {"clock", {"clock"}, P::on_top, true},
      {"radiator", {"radiator"}, P::against_wall, true},
      {"aquarium", {"aquarium"}, P::on_top, true},
      {"printer", {"printer", "scanner"}, P::on_top, true},
      {"coffee machine", {"coffee machine", "coffee maker", "coffee brewer", "espresso", "blender", "toaster"},
       P::on_top, true},
  };
  return rules;
}

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// `keyword` occurs in `text` as whole words ("bath" matches "bath" and "island bath", not "bathmat").
bool has_words(const std::string& text, const std::string& keyword) {
  for (size_t pos = text.find(keyword); pos != std::string::npos; pos = text.find(keyword, pos + 1)) {
    const bool left = pos == 0 || !std::isalnum(static_cast<unsigned char>(text[pos - 1]));
    const size_t end = pos + keyword.size();
    const bool right = end >= text.size() || !std::isalnum(static_cast<unsigned char>(text[end])) ||
                       (text[end] == 's' && (end + 1 >= text.size() || !std::isalnum(static_cast<unsigned char>(text[end + 1]))));
    if (left && right) return true;
  }
  return false;
}

}  // namespace

std::string normalize_category(const CatalogEntry& entry) {
  static const std::vector<std::string> excluded = {"doors and windows", "exterior", "vehicles", "staircases",
                                                    "characters"};
  const std::string sh3d = lower(entry.category);
  if (entry.door_or_window || std::find(excluded.begin(), excluded.end(), sh3d) != excluded.end()) return "";
  const std::string name = lower(entry.name);
  for (const auto& rule : category_rules())
    for (const auto& k : rule.keywords)
      if (has_words(name, k)) return rule.category;
  for (const auto& tag : entry.tags) {
    const std::string t = lower(tag);
    for (const auto& rule : category_rules())
      for (const auto& k : rule.keywords)
        if (has_words(t, k)) return rule.category;
  }
  return "";
}

const CategoryRule* rule_of(const std::string& category) {
  for (const auto& r : category_rules())
    if (r.category == category) return &r;
  return nullptr;
}

const std::vector<RoomType>& room_types() {
  static const std::vector<RoomType> types = {
      {"living room",
       {{"sofa", 1, 2}, {"armchair", 0, 2}, {"table", 1, 1}, {"chair", 0, 3}, {"bookcase", 1, 2}, {"plant", 1, 3},
        {"tv", 0, 1}, {"piano", 0, 1}, {"pendant lamp", 0, 1}, {"vase", 0, 2}, {"lamp", 0, 2}, {"clock", 0, 1},
        {"aquarium", 0, 1}, {"cabinet", 0, 1}},
       "oldWoodenFloor.jpg"},
      {"bedroom",
       {{"bed", 1, 1}, {"wardrobe", 1, 1}, {"nightstand", 1, 2}, {"chair", 0, 1}, {"desk", 0, 1}, {"plant", 0, 1},
        {"lamp", 0, 2}, {"pendant lamp", 0, 1}, {"cabinet", 0, 1}, {"clock", 0, 1}},
       "woodenFloor.jpg"},
      {"kitchen",
       {{"refrigerator", 1, 1}, {"oven", 1, 1}, {"table", 1, 1}, {"chair", 2, 4}, {"cabinet", 1, 2},
        {"washing machine", 0, 1}, {"coffee machine", 0, 1}, {"vase", 0, 1}, {"pendant lamp", 0, 1}},
       "beigeTile.jpg"},
      {"bathroom",
       {{"toilet", 1, 1}, {"sink", 1, 1}, {"bathtub", 0, 1}, {"cabinet", 0, 1}, {"radiator", 0, 1}, {"plant", 0, 1}},
       "blueTiles.jpg"},
      {"office",
       {{"desk", 1, 1}, {"chair", 1, 2}, {"bookcase", 1, 2}, {"cabinet", 0, 1}, {"computer", 0, 1}, {"plant", 0, 2},
        {"lamp", 0, 1}, {"printer", 0, 1}, {"pendant lamp", 0, 1}},
       "greyTile.jpg"},
  };
  return types;
}

const RoomType& room_type(const std::string& name) {
  for (const auto& t : room_types())
    if (t.name == name) return t;
  throw Error("unknown room type '" + name + "'");
}

}  // namespace qnav::sim

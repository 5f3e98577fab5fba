// environment "apartment": furnished multi-room apartments generated from a seed with Sweet
// Home 3D furniture, in a train split of 80 scenes and a test split of 10 from disjoint seeds
// (the paper's Matterport3D 80/10 split). Each built scene is also saved as GLB + JSON so
// that `scene_file` (and any glTF viewer) can open it.
#include <filesystem>

#include "qnav/error.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/sim/apartment_generator.hpp"
#include "qnav/sim/sim_environment.hpp"

namespace {

using namespace qnav;
using namespace qnav::sim;

// Scene seeds: train scenes use 100000 + i, test scenes 900000 + i, so the splits never share a scene.
constexpr std::uint64_t kTrainSeedBase = 100000, kTestSeedBase = 900000;

class ApartmentSource final : public SceneSource {
 public:
  ApartmentSource(const Params& p)
      : train_(p.get_int("train_scenes")), test_(p.get_int("test_scenes")), save_dir_(p.get<std::string>("scene_dir")) {
    options_.min_rooms = p.get_int("min_rooms");
    options_.max_rooms = p.get_int("max_rooms");
    options_.min_area = p.get_double("min_area");
    options_.max_area = p.get_double("max_area");
    options_.hanging_probability = p.get_double("hanging_probability");
    options_.on_top_probability = p.get_double("on_top_probability");
    if (options_.min_rooms > options_.max_rooms)
      throw ConfigError(p.key_path() + ".min_rooms: " + std::to_string(options_.min_rooms) + " exceeds max_rooms (" +
                        std::to_string(options_.max_rooms) + ")");
    if (options_.min_area > options_.max_area)
      throw ConfigError(p.key_path() + ".min_area: " + std::to_string(options_.min_area) + " exceeds max_area (" +
                        std::to_string(options_.max_area) + ")");
    std::vector<std::filesystem::path> files;
    for (const auto& f : p.get<std::vector<std::string>>("catalogs")) files.emplace_back(f);
    if (files.empty()) files = FurnitureCatalog::default_files();
    if (files.empty())
      throw Error("no Sweet Home 3D furniture catalogs: install Debian's sweethome3d-furniture (scripts/setup.sh does) "
                  "or list .sh3f files under 'catalogs'");
    catalog_ = FurnitureCatalog::load(files);
    jar_ = p.get<std::string>("textures_jar");
    if (jar_.empty()) jar_ = default_textures_jar();
  }

  std::string name() const override { return "apartment"; }

  std::vector<std::string> split(const std::string& split) const override {
    const int n = split == "train" ? train_ : split == "test" ? test_ : 0;
    std::vector<std::string> ids;
    for (int i = 0; i < n; ++i) ids.push_back(scene_id(split, i));
    return ids;
  }

  std::shared_ptr<const Scene> load(const std::string& id) override {
    std::uint64_t seed;
    parse(id, seed);
    auto scene = std::make_shared<Scene>(build_apartment(id, seed, options_, catalog_, jar_));
    if (!save_dir_.empty() && !std::filesystem::exists(save_dir_ / (id + ".json"))) save_scene(*scene, save_dir_);
    return scene;
  }

 private:
  static std::string scene_id(const std::string& split, int i) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "apartment_%s_%03d", split.c_str(), i);
    return buf;
  }
  void parse(const std::string& id, std::uint64_t& seed) const {
    int index = -1;
    char split[16] = {0};
    if (std::sscanf(id.c_str(), "apartment_%15[a-z]_%d", split, &index) != 2 || index < 0)
      throw Error("apartment: '" + id + "' is not an apartment scene id (apartment_<split>_<index>)");
    const std::string s = split;
    if (s == "train" && index < train_) seed = kTrainSeedBase + index;
    else if (s == "test" && index < test_) seed = kTestSeedBase + index;
    else throw Error("apartment: no scene '" + id + "' (train_scenes " + std::to_string(train_) + ", test_scenes " +
                     std::to_string(test_) + ")");
  }

  int train_, test_;
  std::filesystem::path save_dir_;
  ApartmentOptions options_;
  FurnitureCatalog catalog_;
  std::filesystem::path jar_;
};

class ApartmentEnvironment final : public SimEnvironment {
 public:
  static ParamList parameters() {
    ParamList p = {
        param<int>("train_scenes", 80, "scenes in the train split (paper: 80)").range(0, 100000),
        param<int>("test_scenes", 10, "scenes in the test split (paper: 10)").range(0, 100000),
        param<std::string>("scene_dir", "data/scenes/apartment", "where built scenes are saved as GLB + JSON ('' = not saved)"),
        param<int>("min_rooms", 3, "fewest rooms per apartment").range(1, 20),
        param<int>("max_rooms", 8, "most rooms per apartment").range(1, 20),
        param<double>("min_area", 40.0, "smallest floor area, m^2").range(10, 1000),
        param<double>("max_area", 150.0, "largest floor area, m^2").range(10, 1000),
        param<double>("hanging_probability", 0.5, "chance per room of an obstacle at flying height").range(0, 1),
        param<double>("on_top_probability", 0.6, "chance a table, desk or shelf top carries a small object").range(0, 1),
        param<std::vector<std::string>>("catalogs", std::vector<std::string>{}, ".sh3f catalogs ([] = Debian's)"),
        param<std::string>("textures_jar", "", "Sweet Home 3D jar with floor and wall textures ('' = Debian's)"),
    };
    for (auto& s : sim_parameters()) p.push_back(s);
    return p;
  }
  ApartmentEnvironment(const Params& p, const PluginContext& ctx)
      : SimEnvironment(std::make_unique<ApartmentSource>(p), sim_options(p, *ctx.settings)) {}
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::Environment, ApartmentEnvironment, "apartment",
                     "furnished multi-room apartments from Sweet Home 3D furniture (80 train / 10 test scenes)")

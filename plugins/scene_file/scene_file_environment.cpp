// environment "scene_file": scenes from mesh files (GLB, glTF, OBJ, PLY, ... anything assimp
// reads) with an instance list in JSON beside each mesh (<mesh stem>.json, as `apartment`
// writes it). User scans (Matterport3D, HM3D) converted to this form fly in the same
// simulator and are judged by the same evaluator; docs/simulator.md says how.
#include <filesystem>
#include <map>

#include "qnav/error.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/sim/sim_environment.hpp"

namespace {

using namespace qnav;
using namespace qnav::sim;
namespace fs = std::filesystem;

class FileSource final : public SceneSource {
 public:
  explicit FileSource(const Params& p) : name_(p.get<std::string>("name")) {
    for (const char* split : {"train", "test"})
      for (const auto& f : p.get<std::vector<std::string>>(split)) {
        const fs::path mesh(f);
        const fs::path json = mesh.parent_path() / (mesh.stem().string() + ".json");
        if (!fs::exists(mesh)) throw ConfigError(std::string(split) + ": mesh file not found: " + f);
        if (!fs::exists(json))
          throw ConfigError(std::string(split) + ": no instance list beside " + f + " (expected " + json.string() + ")");
        files_[mesh.stem().string()] = {mesh, json};
        splits_[split].push_back(mesh.stem().string());
      }
  }
  std::string name() const override { return name_; }
  std::vector<std::string> split(const std::string& s) const override {
    const auto it = splits_.find(s);
    return it == splits_.end() ? std::vector<std::string>{} : it->second;
  }
  std::shared_ptr<const Scene> load(const std::string& id) override {
    const auto it = files_.find(id);
    if (it == files_.end()) throw Error(name_ + ": no scene '" + id + "' among the configured files");
    auto scene = std::make_shared<Scene>(load_scene(it->second.first, it->second.second));
    scene->id = id;  // episodes name scenes by file stem
    return scene;
  }

 private:
  std::string name_;
  std::map<std::string, std::pair<fs::path, fs::path>> files_;
  std::map<std::string, std::vector<std::string>> splits_;
};

class SceneFileEnvironment final : public SimEnvironment {
 public:
  static ParamList parameters() {
    ParamList p = {
        param<std::string>("name", "scene_file", "dataset name (datasets go to <dataset.root>/<name>/<split>)"),
        param<std::vector<std::string>>("train", std::vector<std::string>{}, "mesh files of the train split"),
        param<std::vector<std::string>>("test", std::vector<std::string>{}, "mesh files of the test split"),
    };
    for (auto& s : sim_parameters()) p.push_back(s);
    return p;
  }
  SceneFileEnvironment(const Params& p, const PluginContext& ctx)
      : SimEnvironment(std::make_unique<FileSource>(p), sim_options(p, *ctx.settings)) {}
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::Environment, SceneFileEnvironment, "scene_file",
                     "scenes from GLB / OBJ / ... mesh files with a JSON instance list beside each")

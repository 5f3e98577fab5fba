#pragma once
// What every plugin is and what it is handed when created.
#include <functional>
#include <memory>
#include <string>

#include "qnav/config/params.hpp"

namespace qnav {

class GroundTruth;
class PluginRegistry;
struct Settings;

// Base of every stage interface. The destructor is defined out of line in libqnav so that
// all plugin libraries share one typeinfo per interface (dynamic_cast across .so files).
class Plugin {
 public:
  virtual ~Plugin();
  Plugin() = default;
  Plugin(const Plugin&) = delete;
  Plugin& operator=(const Plugin&) = delete;
};

// Passed to every plugin constructor next to its validated Params.
struct PluginContext {
  const Settings* settings = nullptr;        // the validated top-level sections
  const PluginRegistry* registry = nullptr;  // to create nested plugins
  std::string key_path;                      // where this plugin sits in the config
  bool oracle = false;                       // the config declared this instance an oracle
  // Simulator ground truth: set only for oracle plugins declared `oracle: true`, and only
  // when the environment has ground truth. Its contents follow the current episode.
  const GroundTruth* ground_truth = nullptr;

  // Creates a nested plugin from a `plugin_param` value (e.g. a stop criterion's matcher).
  template <class StageT>
  std::unique_ptr<StageT> create(const StageConfig& config) const;
};

// One registered plugin type.
struct PluginInfo {
  std::string stage;        // the interface's kStageName, e.g. "feature_matcher"
  std::string type;         // the YAML `type:` name, e.g. "orb"
  std::string description;  // one line
  bool oracle = false;      // reads simulator ground truth: allowed only with `oracle: true`
  std::function<ParamList()> parameters;
  std::function<Plugin*(const Params&, const PluginContext&)> factory;
  std::string library;      // absolute path of the .so it came from ("" = built in)
};

}  // namespace qnav

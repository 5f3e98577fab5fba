#pragma once
// The plugin registry (anchor: Nav2's pluginlib, without ROS).
//
// Plugins are MODULE libraries named qnav_*.so. The registry loads every such file in its
// search folders:
//   1. each folder of QNAV_PLUGIN_PATH (colon-separated), in order;
//   2. the plugin folder next to libqnav: <libdir>/qnav/plugins (the build tree and the
//      install tree use the same layout, so both find their own plugins);
//   3. the configured install folder, <prefix>/lib/qnav/plugins.
// Files are loaded in sorted order; the first registration of a (stage, type) wins and later
// ones are reported as shadowed. Libraries are opened with RTLD_NODELETE and never unloaded,
// so no object can outlive its code. A library that fails to load, or that was built against
// another ABI version, is recorded with the reason and reported whenever a type is not found.
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "qnav/config/stage_config.hpp"
#include "qnav/error.hpp"
#include "qnav/plugin/plugin.hpp"

namespace qnav {


class PluginRegistry {
 public:
  struct LoadFailure {
    std::string library;
    std::string reason;  // dlerror() text, or the ABI mismatch
  };
  struct Shadowed {
    std::string stage, type, library, kept_library;
  };

  // A registry over explicit folders (tests, tools); `use_default_folders` appends 2. and 3.
  explicit PluginRegistry(std::vector<std::filesystem::path> folders, bool use_default_folders = false);
  // The process-wide registry over QNAV_PLUGIN_PATH and the default folders.
  static PluginRegistry& global();
  ~PluginRegistry();

  const std::vector<std::filesystem::path>& folders() const { return folders_; }
  // All registered types of one stage (sorted by type), or of all stages if `stage` is empty.
  std::vector<const PluginInfo*> list(const std::string& stage = "") const;
  const PluginInfo* find(const std::string& stage, const std::string& type) const;
  // Every (stage, type) named `type` in any stage.
  std::vector<const PluginInfo*> find_type(const std::string& type) const;
  const std::vector<LoadFailure>& failures() const;
  const std::vector<Shadowed>& shadowed() const;
  // Libraries loaded, including those that registered nothing.
  std::vector<std::string> libraries() const;

  // Looks up the plugin named by `config.type()` for `stage` and validates its parameters.
  // Throws PluginError for an unknown type (listing the stage's types, the folders searched
  // and the libraries that failed to load) and ConfigError for bad parameters.
  Params validate(const std::string& stage, const StageConfig& config, const PluginInfo** info = nullptr) const;

  // Creates the plugin named by `config` for stage interface StageT.
  // `ground_truth` reaches the plugin only if its config declares `oracle: true`.
  template <class StageT>
  std::unique_ptr<StageT> create(const StageConfig& config, const Settings& settings,
                                 const GroundTruth* ground_truth = nullptr) const {
    Plugin* p = create_plugin(StageT::kStageName, config, settings, ground_truth);
    StageT* typed = dynamic_cast<StageT*>(p);
    if (!typed) {
      delete p;
      throw PluginError(config.key_path + ": type '" + config.type() + "' does not implement " + StageT::kStageName);
    }
    return std::unique_ptr<StageT>(typed);
  }

  // Untyped creation (the caller owns the result).
  Plugin* create_plugin(const std::string& stage, const StageConfig& config, const Settings& settings,
                        const GroundTruth* ground_truth = nullptr) const;

  // An error message for an unknown `type` of `stage` (exposed for tests and the CLI).
  std::string unknown_type_message(const std::string& stage, const std::string& type) const;

 private:
  void ensure_loaded() const;
  struct State;
  std::vector<std::filesystem::path> folders_;
  mutable std::once_flag loaded_;
  std::unique_ptr<State> state_;
};

// The folders the global registry searches (2. and 3. above, after QNAV_PLUGIN_PATH).
std::vector<std::filesystem::path> default_plugin_folders();
// Note: PluginInfo pointers (PipelineEntry::info) point into the registry; keep the registry
// alive as long as anything it created or described.

template <class StageT>
std::unique_ptr<StageT> PluginContext::create(const StageConfig& config) const {
  if (!registry || !settings) throw PluginError(key_path + ": no plugin registry in this context");
  return registry->create<StageT>(config, *settings, ground_truth);
}

}  // namespace qnav

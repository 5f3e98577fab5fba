#pragma once
// Composed YAML configs (anchors: habitat-lab's composed configs, Hydra).
//
//  * `defaults: [a.yaml, b.yaml]` lists parent files, resolved relative to the including file,
//    then to each folder of QNAV_CONFIG_PATH, then to the installed configs folder. Parents are
//    merged in order (later wins) and the file's own keys win over all parents.
//  * Maps merge deeply; lists and scalars replace; `null` (or `~`) removes a key or a whole stage.
//  * `key.path=value` overrides (parsed as YAML: numbers, booleans, strings, [lists]) win over
//    every file; `key.path=null` removes.
//  * A scalar that is exactly `${key.path}` is replaced by the value at that path after all
//    merging, so one setting (say map.resolution) can feed several plugins.
// Every key remembers the file and line (or the override) that set it, for error messages.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "qnav/config/stage_config.hpp"

namespace qnav {

class Config {
 public:
  Config();
  // Loads and composes `file`, then applies `overrides` ("key.path=value") and interpolations.
  static Config load(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});
  // Composes YAML text as if it were a file named `source_name` in folder `base_dir`.
  static Config parse(const std::string& yaml_text, const std::string& source_name,
                      const std::filesystem::path& base_dir = std::filesystem::current_path(),
                      const std::vector<std::string>& overrides = {});

  const YAML::Node& root() const { return root_; }
  // The node at a dotted key path (an invalid/undefined node if absent).
  YAML::Node at(const std::string& key_path) const;
  bool has(const std::string& key_path) const;
  // Where the value at `key_path` (or its nearest ancestor) was set: "file.yaml:12".
  std::string origin(const std::string& key_path) const;
  const std::shared_ptr<const Origins>& origins() const { return origins_const_; }
  // The files composed, in merge order (parents first).
  const std::vector<std::string>& files() const { return files_; }
  // The stage map at `key_path` with its origins, for the plugin registry.
  StageConfig stage(const std::string& key_path) const;
  // The merged config as YAML text (what a results folder stores as config.yaml).
  std::string to_yaml() const;

 private:
  void apply_overrides(const std::vector<std::string>& overrides);
  void apply_override(const std::string& assignment);
  bool reaches_into_interpolation(const std::string& assignment) const;
  void resolve_interpolations();

  YAML::Node root_;
  std::shared_ptr<Origins> origins_;
  std::shared_ptr<const Origins> origins_const_;
  std::vector<std::string> files_;
};

// Folders searched for `defaults:` entries after the including file's folder.
std::vector<std::filesystem::path> config_search_path();

}  // namespace qnav

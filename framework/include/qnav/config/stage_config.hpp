#pragma once
// The configuration of one plugin instance: its YAML map (with `type:`), where it sits in the
// merged config, and where each of its keys came from, so errors can name file, line and key.
#include <map>
#include <memory>
#include <string>

#include <yaml-cpp/yaml.h>

namespace qnav {

// key path ("pipeline.occupancy_map.resolution") -> "file.yaml:12" or "override 'a.b=1'"
using Origins = std::map<std::string, std::string>;

struct StageConfig {
  YAML::Node node;       // a map; node["type"] names the plugin type
  std::string key_path;  // where the map sits in the merged config
  std::shared_ptr<const Origins> origins;

  static StageConfig of_type(const std::string& type);
  std::string type() const;  // "" if absent or not a string
  // Where `key_path + "." + key` (or the map itself for "") was set, for error messages.
  std::string origin(const std::string& key = "") const;
  std::string child_path(const std::string& key) const { return key_path.empty() ? key : key_path + "." + key; }
};

// The origin of `path` or of its nearest ancestor recorded in `origins`.
std::string origin_of(const Origins* origins, const std::string& path);

}  // namespace qnav

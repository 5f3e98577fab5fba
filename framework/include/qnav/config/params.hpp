#pragma once
// Validated parameter values handed to a plugin's constructor.
#include <string>
#include <utility>
#include <vector>

#include "qnav/config/param_spec.hpp"
#include "qnav/error.hpp"

namespace qnav {

class Params {
 public:
  Params() = default;
  Params(std::string key_path, std::vector<std::pair<std::string, ParamValue>> values)
      : key_path_(std::move(key_path)), values_(std::move(values)) {}

  // The value of a declared parameter. T is the stored type: bool, std::int64_t, double,
  // std::string, std::vector<double>, std::vector<std::int64_t>, std::vector<std::string> or
  // StageConfig. Asking for an undeclared name or a wrong type is a programming error (Error).
  template <class T>
  const T& get(const std::string& name) const {
    const ParamValue& v = value(name);
    if (const T* p = std::get_if<T>(&v)) return *p;
    throw Error("parameter '" + name + "' of " + key_path_ + " is not of the requested C++ type");
  }
  // Integers widened to int for convenience.
  int get_int(const std::string& name) const { return static_cast<int>(get<std::int64_t>(name)); }
  double get_double(const std::string& name) const { return get<double>(name); }

  const ParamValue& value(const std::string& name) const;
  bool has(const std::string& name) const;
  const std::string& key_path() const { return key_path_; }
  const std::vector<std::pair<std::string, ParamValue>>& items() const { return values_; }

 private:
  std::string key_path_;
  std::vector<std::pair<std::string, ParamValue>> values_;
};

// A value as one line of YAML flow text: 0.5, true, "orb", [1, 2], {type: orb, ...}.
std::string to_yaml_text(const ParamValue& value);

// Checks `node` (a map, or null for "all defaults") against `specs`. Unknown keys (except
// those in `reserved`), wrong types and out-of-range values throw ConfigError naming the
// origin (file:line), the key path and the value. Missing optional keys take their default.
Params validate_params(const YAML::Node& node, const ParamList& specs, const std::string& key_path,
                       const std::shared_ptr<const Origins>& origins, const std::vector<std::string>& reserved = {});

// The closest of `candidates` to `word` by edit distance, or "" if none is close.
std::string closest_match(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace qnav

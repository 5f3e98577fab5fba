#pragma once
// Parameter declarations (name, type, default, range, one-line doc). Every plugin declares
// its parameters with these; the config checker validates YAML against them and the config
// reference in docs/ is generated from them, so the three can never disagree.
#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "qnav/config/stage_config.hpp"

namespace qnav {

enum class ParamType { boolean, integer, number, string, number_list, integer_list, string_list, plugin };
const char* to_string(ParamType type);

// A validated value. `StageConfig` is a nested plugin configuration (a map with `type:`).
using ParamValue = std::variant<std::monostate, bool, std::int64_t, double, std::string, std::vector<double>,
                                std::vector<std::int64_t>, std::vector<std::string>, StageConfig>;

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::number;
  ParamValue default_value;   // std::monostate when required
  std::string doc;            // one line
  std::optional<double> min;  // numbers, integers and list elements
  std::optional<double> max;
  std::vector<std::string> choices;  // strings and string-list elements; empty = any
  std::string stage;                 // plugin parameters: the stage interface of the nested plugin
  bool narrow_int = false;           // declared as `int`: values must fit 32 bits (Params::get_int)
  // Environment parameters: part of a dataset's record (dataset_check.hpp). False for those that
  // say how fast frames are made, not what is in them (threads, caches, a ray kernel).
  bool in_dataset_record = true;

  bool required() const { return std::holds_alternative<std::monostate>(default_value); }

  // Builders, chainable on temporaries: param<double>("x", 1.0, "doc").range(0, 10)
  ParamSpec range(double lo, double hi) const;
  ParamSpec at_least(double lo) const;
  ParamSpec at_most(double hi) const;
  ParamSpec one_of(std::vector<std::string> allowed) const;
  ParamSpec outside_dataset_record() const;  // in_dataset_record = false

  // "[0, 10]", "≥ 0", "one of: a, b" or "" for the reference docs and error messages.
  std::string constraint_text() const;
};

using ParamList = std::vector<ParamSpec>;

// Appends lists (a plugin's own parameters + a shared block, e.g. NodeCommitment's).
inline ParamList operator+(ParamList a, const ParamList& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

namespace detail {
template <class T> struct ParamTypeOf;
template <> struct ParamTypeOf<bool> { static constexpr ParamType value = ParamType::boolean; using stored = bool; };
template <> struct ParamTypeOf<int> { static constexpr ParamType value = ParamType::integer; using stored = std::int64_t; };
template <> struct ParamTypeOf<std::int64_t> { static constexpr ParamType value = ParamType::integer; using stored = std::int64_t; };
template <> struct ParamTypeOf<double> { static constexpr ParamType value = ParamType::number; using stored = double; };
template <> struct ParamTypeOf<std::string> { static constexpr ParamType value = ParamType::string; using stored = std::string; };
template <> struct ParamTypeOf<const char*> { static constexpr ParamType value = ParamType::string; using stored = std::string; };
template <> struct ParamTypeOf<std::vector<double>> { static constexpr ParamType value = ParamType::number_list; using stored = std::vector<double>; };
template <> struct ParamTypeOf<std::vector<std::int64_t>> { static constexpr ParamType value = ParamType::integer_list; using stored = std::vector<std::int64_t>; };
template <> struct ParamTypeOf<std::vector<std::string>> { static constexpr ParamType value = ParamType::string_list; using stored = std::vector<std::string>; };
}  // namespace detail

// An optional parameter with a default.
template <class T>
ParamSpec param(std::string name, T default_value, std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = detail::ParamTypeOf<T>::value;
  s.default_value = typename detail::ParamTypeOf<T>::stored(default_value);
  s.doc = std::move(doc);
  s.narrow_int = std::is_same_v<T, int>;
  return s;
}

// A parameter the config must set.
template <class T>
ParamSpec required_param(std::string name, std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = detail::ParamTypeOf<T>::value;
  s.doc = std::move(doc);
  s.narrow_int = std::is_same_v<T, int>;
  return s;
}

// A nested plugin of stage `StageT` (a map with `type:` and that plugin's parameters),
// defaulting to `{type: default_type}`; an empty default_type makes it required.
template <class StageT>
ParamSpec plugin_param(std::string name, const std::string& default_type, std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::plugin;
  s.stage = StageT::kStageName;
  if (!default_type.empty()) s.default_value = StageConfig::of_type(default_type);
  s.doc = std::move(doc);
  return s;
}

}  // namespace qnav

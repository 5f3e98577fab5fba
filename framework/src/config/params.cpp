// Validation of YAML against parameter declarations, with errors that name origin, key and value.
#include "qnav/config/params.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace qnav {

const char* to_string(ParamType type) {
  switch (type) {
    case ParamType::boolean: return "bool";
    case ParamType::integer: return "int";
    case ParamType::number: return "double";
    case ParamType::string: return "string";
    case ParamType::number_list: return "list of double";
    case ParamType::integer_list: return "list of int";
    case ParamType::string_list: return "list of string";
    case ParamType::plugin: return "plugin";
  }
  return "?";
}

ParamSpec ParamSpec::range(double lo, double hi) const {
  ParamSpec s = *this;
  s.min = lo;
  s.max = hi;
  return s;
}
ParamSpec ParamSpec::at_least(double lo) const {
  ParamSpec s = *this;
  s.min = lo;
  return s;
}
ParamSpec ParamSpec::at_most(double hi) const {
  ParamSpec s = *this;
  s.max = hi;
  return s;
}
ParamSpec ParamSpec::one_of(std::vector<std::string> allowed) const {
  ParamSpec s = *this;
  s.choices = std::move(allowed);
  return s;
}
ParamSpec ParamSpec::outside_dataset_record() const {
  ParamSpec s = *this;
  s.in_dataset_record = false;
  return s;
}

namespace {
void set_flow(YAML::Node n) {
  if (n.IsMap() || n.IsSequence()) {
    n.SetStyle(YAML::EmitterStyle::Flow);
    if (n.IsMap())
      for (auto kv : n) set_flow(kv.second);
    else
      for (auto child : n) set_flow(child);
  }
}
// A node as one line of flow YAML, whatever style it was written in.
std::string flow_text(const YAML::Node& n) {
  YAML::Node copy = YAML::Clone(n);
  set_flow(copy);
  YAML::Emitter e;
  e << copy;
  return e.c_str();
}
std::string number_text(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}
std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}
}  // namespace

std::string ParamSpec::constraint_text() const {
  if (!choices.empty()) return "one of: " + join(choices, ", ");
  if (min && max) return "[" + number_text(*min) + ", " + number_text(*max) + "]";
  if (min) return ">= " + number_text(*min);
  if (max) return "<= " + number_text(*max);
  if (type == ParamType::plugin) return "a " + stage + " plugin";
  return "";
}

const ParamValue& Params::value(const std::string& name) const {
  for (const auto& [k, v] : values_)
    if (k == name) return v;
  throw Error("plugin at " + key_path_ + " asked for undeclared parameter '" + name + "'");
}

bool Params::has(const std::string& name) const {
  return std::any_of(values_.begin(), values_.end(), [&](const auto& kv) { return kv.first == name; });
}

StageConfig StageConfig::of_type(const std::string& type) {
  StageConfig c;
  c.node = YAML::Node(YAML::NodeType::Map);
  c.node["type"] = type;
  return c;
}

std::string StageConfig::type() const {
  if (!node.IsDefined() || !node.IsMap()) return "";
  const YAML::Node t = node["type"];
  return t && t.IsScalar() ? t.Scalar() : "";
}

std::string StageConfig::origin(const std::string& key) const {
  return origin_of(origins.get(), key.empty() ? key_path : child_path(key));
}

std::string origin_of(const Origins* origins, const std::string& path) {
  if (!origins) return "<built-in default>";
  std::string p = path;
  while (true) {
    auto it = origins->find(p);
    if (it != origins->end()) return it->second;
    const auto cut = p.find_last_of(".[");
    if (cut == std::string::npos || p.empty()) break;
    p = p.substr(0, cut);
  }
  auto it = origins->find("");
  return it != origins->end() ? it->second : "<built-in default>";
}

std::string closest_match(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_d = std::max<size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    // Levenshtein distance, two rows.
    std::vector<size_t> prev(c.size() + 1), cur(c.size() + 1);
    for (size_t j = 0; j <= c.size(); ++j) prev[j] = j;
    for (size_t i = 1; i <= word.size(); ++i) {
      cur[0] = i;
      for (size_t j = 1; j <= c.size(); ++j)
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (word[i - 1] == c[j - 1] ? 0 : 1)});
      std::swap(prev, cur);
    }
    if (prev[c.size()] < best_d) {
      best_d = prev[c.size()];
      best = c;
    }
  }
  return best;
}

namespace {

std::string scalar_text(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "null";
  if (n.IsScalar()) return "\"" + n.Scalar() + "\"";
  return flow_text(n);
}

[[noreturn]] void fail(const std::shared_ptr<const Origins>& origins, const std::string& path, const std::string& what) {
  throw ConfigError(origin_of(origins.get(), path) + ": " + path + ": " + what);
}

double to_number(const YAML::Node& n, const std::shared_ptr<const Origins>& o, const std::string& path, bool integer) {
  if (!n.IsScalar()) fail(o, path, "expected " + std::string(integer ? "an integer" : "a number") + ", got " + scalar_text(n));
  const std::string& s = n.Scalar();
  if (integer) {
    std::int64_t v;
    if (!YAML::convert<std::int64_t>::decode(n, v)) fail(o, path, "value " + scalar_text(n) + " is not an integer");
    return static_cast<double>(v);
  }
  double v;
  // yaml-cpp also decodes "true" etc. as numbers in some versions; insist on a numeric look.
  if (s.empty() || !YAML::convert<double>::decode(n, v)) fail(o, path, "value " + scalar_text(n) + " is not a number");
  if (std::isnan(v)) fail(o, path, "value " + scalar_text(n) + " is not a number (NaN)");
  return v;
}

void check_range(const ParamSpec& spec, double v, const std::shared_ptr<const Origins>& o, const std::string& path,
                 const YAML::Node& n) {
  if ((spec.min && v < *spec.min) || (spec.max && v > *spec.max))
    fail(o, path, "value " + scalar_text(n) + " is out of range " + spec.constraint_text());
}

void check_choice(const ParamSpec& spec, const std::string& v, const std::shared_ptr<const Origins>& o,
                  const std::string& path) {
  if (!spec.choices.empty() && std::find(spec.choices.begin(), spec.choices.end(), v) == spec.choices.end())
    fail(o, path, "value \"" + v + "\" is not " + spec.constraint_text());
}

ParamValue convert(const ParamSpec& spec, const YAML::Node& n, const std::shared_ptr<const Origins>& o,
                   const std::string& path) {
  switch (spec.type) {
    case ParamType::boolean: {
      bool b;
      if (!n.IsScalar() || !YAML::convert<bool>::decode(n, b))
        fail(o, path, "value " + scalar_text(n) + " is not a boolean (true or false)");
      return b;
    }
    case ParamType::integer: {
      const double v = to_number(n, o, path, true);
      check_range(spec, v, o, path, n);
      if (spec.narrow_int && (v < -2147483648.0 || v > 2147483647.0))
        fail(o, path, "value " + scalar_text(n) + " does not fit a 32-bit integer");
      return n.as<std::int64_t>();
    }
    case ParamType::number: {
      const double v = to_number(n, o, path, false);
      check_range(spec, v, o, path, n);
      return v;
    }
    case ParamType::string: {
      if (!n.IsScalar()) fail(o, path, "expected a string, got " + scalar_text(n));
      check_choice(spec, n.Scalar(), o, path);
      return n.Scalar();
    }
    case ParamType::number_list:
    case ParamType::integer_list:
    case ParamType::string_list: {
      if (!n.IsSequence()) fail(o, path, "expected a " + std::string(to_string(spec.type)) + ", got " + scalar_text(n));
      std::vector<double> nums;
      std::vector<std::int64_t> ints;
      std::vector<std::string> strs;
      for (size_t i = 0; i < n.size(); ++i) {
        const std::string ep = path + "[" + std::to_string(i) + "]";
        if (spec.type == ParamType::string_list) {
          if (!n[i].IsScalar()) fail(o, ep, "expected a string, got " + scalar_text(n[i]));
          check_choice(spec, n[i].Scalar(), o, ep);
          strs.push_back(n[i].Scalar());
        } else {
          const bool integer = spec.type == ParamType::integer_list;
          const double v = to_number(n[i], o, ep, integer);
          check_range(spec, v, o, ep, n[i]);
          if (integer) ints.push_back(n[i].as<std::int64_t>());
          else nums.push_back(v);
        }
      }
      if (spec.type == ParamType::string_list) return strs;
      if (spec.type == ParamType::integer_list) return ints;
      return nums;
    }
    case ParamType::plugin: {
      StageConfig sc;
      if (n.IsScalar()) {  // shorthand: `matcher: orb` means `matcher: {type: orb}`
        sc = StageConfig::of_type(n.Scalar());
      } else if (n.IsMap()) {
        sc.node = YAML::Clone(n);
      } else {
        fail(o, path, "expected a " + spec.stage + " plugin ({type: ...}), got " + scalar_text(n));
      }
      sc.key_path = path;
      sc.origins = o;
      return sc;
    }
  }
  fail(o, path, "unsupported parameter type");
}

}  // namespace

Params validate_params(const YAML::Node& node, const ParamList& specs, const std::string& key_path,
                       const std::shared_ptr<const Origins>& origins, const std::vector<std::string>& reserved) {
  auto child = [&](const std::string& k) { return key_path.empty() ? k : key_path + "." + k; };
  if (node.IsDefined() && !node.IsNull() && !node.IsMap())
    fail(origins, key_path, "expected a map of parameters, got " + scalar_text(node));

  std::vector<std::string> names;
  for (const auto& s : specs) names.push_back(s.name);
  if (node.IsMap()) {
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) fail(origins, key_path, "map keys must be strings");
      const std::string key = kv.first.Scalar();
      if (std::find(reserved.begin(), reserved.end(), key) != reserved.end()) continue;
      if (std::find(names.begin(), names.end(), key) != names.end()) continue;
      std::vector<std::string> all = names;
      all.insert(all.end(), reserved.begin(), reserved.end());
      const std::string guess = closest_match(key, all);
      fail(origins, child(key),
           "unknown key" + (guess.empty() ? std::string() : " (did you mean '" + guess + "'?)") +
               "; valid keys: " + (all.empty() ? std::string("none") : join(all, ", ")));
    }
  }

  std::vector<std::pair<std::string, ParamValue>> values;
  for (const auto& spec : specs) {
    const YAML::Node v = node.IsMap() ? node[spec.name] : YAML::Node();
    if (!v.IsDefined() || v.IsNull()) {
      if (spec.required())
        fail(origins, child(spec.name),
             "required key is missing (" + std::string(to_string(spec.type)) + ": " + spec.doc + ")");
      ParamValue def = spec.default_value;
      if (auto* sc = std::get_if<StageConfig>(&def)) {
        sc->key_path = child(spec.name);
        sc->origins = origins;
      }
      values.emplace_back(spec.name, std::move(def));
      continue;
    }
    values.emplace_back(spec.name, convert(spec, v, origins, child(spec.name)));
  }
  return Params(key_path, std::move(values));
}

std::string to_yaml_text(const ParamValue& value) {
  struct Visitor {
    std::string operator()(std::monostate) const { return "(required)"; }
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const { return number_text(d); }
    std::string operator()(const std::string& s) const { return "\"" + s + "\""; }
    std::string operator()(const std::vector<double>& v) const {
      std::vector<std::string> p;
      for (double d : v) p.push_back(number_text(d));
      return "[" + join(p, ", ") + "]";
    }
    std::string operator()(const std::vector<std::int64_t>& v) const {
      std::vector<std::string> p;
      for (auto i : v) p.push_back(std::to_string(i));
      return "[" + join(p, ", ") + "]";
    }
    std::string operator()(const std::vector<std::string>& v) const {
      std::vector<std::string> p;
      for (const auto& s : v) p.push_back("\"" + s + "\"");
      return "[" + join(p, ", ") + "]";
    }
    std::string operator()(const StageConfig& c) const { return flow_text(c.node); }
  };
  return std::visit(Visitor{}, value);
}

}  // namespace qnav

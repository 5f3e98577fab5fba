// Config composition: defaults lists, deep merge, null removal, overrides, interpolation.
#include "qnav/config/config.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <fstream>
#include <functional>
#include <regex>
#include <sstream>

#include "qnav/error.hpp"

namespace fs = std::filesystem;

namespace qnav {

namespace {

// One layer of the composition: a document and where it came from. A config is the ordered
// list of layers of all its ancestors (parents first, depth first) followed by its own, and
// applying the layers in order gives "later wins" and lets a `null` remove a key set by any
// earlier layer, including a sibling parent.
struct Layer {
  YAML::Node doc;
  std::string source;  // file path, or "override 'k=v'"
  bool has_lines = true;
};

// Map keys must be strings; anything else (`? [a]: 1`, `~: 1`) is an error naming the line.
std::string key_string(const YAML::Node& key, const std::string& where) {
  if (!key.IsScalar())
    throw ConfigError(where + ":" + std::to_string(key.Mark().line + 1) + ": map keys must be strings");
  return key.Scalar();
}

std::string join_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream is(s);
  while (std::getline(is, cur, sep)) out.push_back(cur);
  return out;
}

void erase_under(Origins& origins, const std::string& path) {
  for (auto it = origins.lower_bound(path); it != origins.end();) {
    const std::string& k = it->first;
    if (k.compare(0, path.size(), path) != 0) break;
    if (k.size() == path.size() || k[path.size()] == '.' || k[path.size()] == '[') it = origins.erase(it);
    else ++it;
  }
}

std::string label(const Layer& layer, const YAML::Node& node) {
  if (!layer.has_lines) return layer.source;
  return layer.source + ":" + std::to_string(node.Mark().line + 1);
}

void record_all(Origins& origins, const YAML::Node& node, const std::string& path, const Layer& layer) {
  origins[path] = label(layer, node);
  if (node.IsMap()) {
    for (const auto& kv : node) record_all(origins, kv.second, join_path(path, key_string(kv.first, layer.source)), layer);
  } else if (node.IsSequence()) {
    for (size_t i = 0; i < node.size(); ++i) record_all(origins, node[i], path + "[" + std::to_string(i) + "]", layer);
  }
}

// Drops null values (removal markers) that no earlier layer had anything to remove from.
void drop_nulls(YAML::Node node) {
  if (!node.IsMap()) return;
  std::vector<std::string> nulls;
  for (const auto& kv : node) {
    if (kv.second.IsNull()) nulls.push_back(kv.first.Scalar());
    else drop_nulls(kv.second);
  }
  for (const auto& k : nulls) node.remove(k);
}

// A plugin map whose `type:` changes is replaced whole: the old type's parameters mean nothing
// to the new type (swapping the stop criterion must not inherit the old one's keys).
bool changes_type(const YAML::Node& existing, const YAML::Node& value) {
  const YAML::Node old_type = existing["type"], new_type = value["type"];
  return old_type && new_type && old_type.IsScalar() && new_type.IsScalar() && old_type.Scalar() != new_type.Scalar();
}

void merge(YAML::Node dst, const YAML::Node& src, const std::string& path, Origins& origins, const Layer& layer) {
  for (const auto& kv : src) {
    const std::string key = key_string(kv.first, layer.source);
    const std::string p = join_path(path, key);
    const YAML::Node& value = kv.second;
    const YAML::Node& cdst = dst;
    const YAML::Node existing = cdst[key];
    if (value.IsNull()) {  // `key: null` removes the key (a parameter or a whole stage)
      dst.remove(key);
      erase_under(origins, p);
      continue;
    }
    if (existing && existing.IsMap() && value.IsMap() && !changes_type(existing, value)) {
      merge(dst[key], value, p, origins, layer);
      continue;
    }
    YAML::Node copy = YAML::Clone(value);
    if (!existing && copy.IsMap() && copy.size() > 0) {
      // Removing keys under a key that does not exist (any more) removes nothing: do not
      // leave an empty map behind that would later fail as a stage without `type:`.
      drop_nulls(copy);
      if (copy.size() == 0) continue;
    }
    erase_under(origins, p);
    dst[key] = copy;
    record_all(origins, value, p, layer);
  }
}

fs::path libqnav_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&config_search_path), &info) && info.dli_fname)
    return fs::weakly_canonical(fs::path(info.dli_fname)).parent_path();
  return {};
}

YAML::Node read_yaml_file(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw ConfigError(file.string() + ": cannot open config file");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    YAML::Node doc = YAML::Load(ss.str());
    return doc;
  } catch (const YAML::Exception& e) {
    throw ConfigError(file.string() + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                      ": YAML syntax error: " + e.msg);
  }
}

class Composer {
 public:
  std::vector<Layer> layers;
  std::vector<std::string> files;

  void add_document(YAML::Node doc, const std::string& source, const fs::path& base_dir) {
    if (!doc.IsDefined() || doc.IsNull()) doc = YAML::Node(YAML::NodeType::Map);
    if (!doc.IsMap()) throw ConfigError(source + ": the top level of a config must be a map of keys");
    if (const YAML::Node defaults = doc["defaults"]) {
      std::vector<std::pair<std::string, YAML::Node>> parents;
      if (defaults.IsScalar()) parents.emplace_back(defaults.Scalar(), defaults);
      else if (defaults.IsSequence())
        for (const auto& d : defaults) {
          if (!d.IsScalar())
            throw ConfigError(source + ":" + std::to_string(d.Mark().line + 1) +
                              ": defaults: each entry must be a file name");
          parents.emplace_back(d.Scalar(), d);
        }
      else if (!defaults.IsNull())
        throw ConfigError(source + ":" + std::to_string(defaults.Mark().line + 1) +
                          ": defaults: expected a list of parent config files");
      for (const auto& [name, node] : parents)
        add_file(resolve(name, base_dir, source + ":" + std::to_string(node.Mark().line + 1)));
      doc.remove("defaults");
    }
    layers.push_back(Layer{doc, source, true});
  }

  void add_file(const fs::path& file) {
    const fs::path canonical = fs::weakly_canonical(file);
    for (const auto& open : stack_)
      if (open == canonical) {
        std::string cycle;
        for (const auto& s : stack_) cycle += s.string() + " -> ";
        throw ConfigError(file.string() + ": defaults form a cycle: " + cycle + canonical.string());
      }
    stack_.push_back(canonical);
    add_document(read_yaml_file(file), file.lexically_normal().string(), file.parent_path());
    files.push_back(file.lexically_normal().string());  // after its parents: merge order
    stack_.pop_back();
  }

  static fs::path resolve(const std::string& name, const fs::path& base_dir, const std::string& where) {
    std::vector<fs::path> tried;
    const fs::path p(name);
    if (p.is_absolute()) {
      if (fs::is_regular_file(p)) return p;
      tried.push_back(p);
    } else {
      std::vector<fs::path> dirs{base_dir};
      for (const auto& d : config_search_path()) dirs.push_back(d);
      for (const auto& d : dirs) {
        const fs::path candidate = d / p;
        if (fs::is_regular_file(candidate)) return candidate;
        tried.push_back(candidate);
      }
    }
    std::string list;
    for (const auto& t : tried) list += "\n  " + t.string();
    throw ConfigError(where + ": defaults: cannot find config '" + name + "'; looked in:" + list);
  }

 private:
  std::vector<fs::path> stack_;
};

}  // namespace

std::vector<fs::path> config_search_path() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("QNAV_CONFIG_PATH"))
    for (const auto& d : split(env, ':'))
      if (!d.empty()) dirs.emplace_back(d);
  const fs::path lib = libqnav_dir();
  std::error_code ec;
  if (!lib.empty() && fs::equivalent(lib, QNAV_BUILD_LIB_DIR, ec)) {
    if (fs::is_directory(QNAV_SOURCE_CONFIG_DIR)) dirs.emplace_back(QNAV_SOURCE_CONFIG_DIR);
  } else if (!lib.empty()) {
    const fs::path installed = (lib / QNAV_LIB_TO_CONFIGS).lexically_normal();
    if (fs::is_directory(installed)) dirs.push_back(installed);
  }
  return dirs;
}

Config::Config()
    : root_(YAML::NodeType::Map), origins_(std::make_shared<Origins>()), origins_const_(origins_) {}

namespace {
void apply_layers(YAML::Node& root, Origins& origins, const std::vector<Layer>& layers) {
  for (const auto& layer : layers) merge(root, layer.doc, "", origins, layer);
  drop_nulls(root);
}
}  // namespace

Config Config::load(const fs::path& file, const std::vector<std::string>& overrides) {
  fs::path path = file;
  if (!fs::is_regular_file(path) && path.is_relative()) {
    for (const auto& d : config_search_path())
      if (fs::is_regular_file(d / file)) {
        path = d / file;
        break;
      }
  }
  if (!fs::is_regular_file(path)) {
    std::string where = "\n  " + fs::absolute(file).string();
    if (file.is_relative())
      for (const auto& d : config_search_path()) where += "\n  " + (d / file).string();
    throw ConfigError(file.string() + ": config file not found; looked for:" + where);
  }
  Composer composer;
  composer.add_file(path);
  Config c;
  c.files_ = composer.files;
  apply_layers(c.root_, *c.origins_, composer.layers);
  c.apply_overrides(overrides);
  c.resolve_interpolations();
  return c;
}

Config Config::parse(const std::string& yaml_text, const std::string& source_name, const fs::path& base_dir,
                     const std::vector<std::string>& overrides) {
  YAML::Node doc;
  try {
    doc = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source_name + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                      ": YAML syntax error: " + e.msg);
  }
  Composer composer;
  composer.add_document(doc, source_name, base_dir);
  Config c;
  c.files_ = composer.files;
  c.files_.push_back(source_name);
  apply_layers(c.root_, *c.origins_, composer.layers);
  c.apply_overrides(overrides);
  c.resolve_interpolations();
  return c;
}

bool Config::reaches_into_interpolation(const std::string& assignment) const {
  static const std::regex whole(R"(^\$\{([A-Za-z0-9_.\-]+)\}$)");
  const auto parts = split(assignment.substr(0, assignment.find('=')), '.');
  std::string prefix;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    prefix = join_path(prefix, parts[i]);
    const YAML::Node node = at(prefix);
    if (!node.IsDefined()) return false;
    if (node.IsScalar() && std::regex_match(node.Scalar(), whole)) return true;
  }
  return false;
}

void Config::apply_overrides(const std::vector<std::string>& overrides) {
  // Overrides that edit a copy of an interpolated map go last, so the copy sees every other
  // override whatever the order on the command line.
  std::vector<std::string> into_copies;
  for (const auto& o : overrides) {
    if (reaches_into_interpolation(o)) into_copies.push_back(o);
    else apply_override(o);
  }
  for (const auto& o : into_copies) apply_override(o);
}

void Config::apply_override(const std::string& assignment) {
  const std::string where = "override '" + assignment + "'";
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(where + ": expected key.path=value (for example map.resolution=0.2)");
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  if (text.find_first_not_of(" \t") == std::string::npos)
    throw ConfigError(where + ": no value after '=' (write key=null to remove a key)");
  const auto parts = split(key, '.');
  for (const auto& p : parts)
    if (p.empty()) throw ConfigError(where + ": empty component in key path '" + key + "'");
  if (parts.front() == "defaults") throw ConfigError(where + ": 'defaults' cannot be overridden; edit the file");
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(where + ": cannot parse value '" + text + "' as YAML: " + e.msg);
  }
  // Only an explicit null removes; text that YAML reads as nothing (`#fff`) stays a string.
  static const std::regex explicit_null(R"(^\s*(null|Null|NULL|~)\s*$)");
  if (value.IsNull() && !std::regex_match(text, explicit_null)) value = YAML::Node(text);
  // An override that reaches into an interpolated map (`matcher: ${pipeline.feature_matcher}`,
  // then `pipeline.stop_criterion.matcher.ratio=0.7`) first copies the referenced map in, so the
  // override edits that copy instead of replacing the reference with a one-key map.
  {
    static const std::regex whole(R"(^\$\{([A-Za-z0-9_.\-]+)\}$)");
    std::string prefix;
    for (size_t i = 0; i + 1 < parts.size(); ++i) {
      prefix = join_path(prefix, parts[i]);
      YAML::Node node = at(prefix);
      std::smatch m;
      if (!node.IsDefined()) break;
      const std::string scalar = node.IsScalar() ? node.Scalar() : std::string();
      if (!node.IsScalar() || !std::regex_match(scalar, m, whole)) continue;
      const YAML::Node target = at(m[1]);
      if (!target.IsDefined() || !target.IsMap()) break;
      node = YAML::Clone(target);
      record_all(*origins_, target, prefix, Layer{target, "${" + std::string(m[1]) + "} at " + origin(prefix), false});
    }
  }
  // Build {a: {b: {c: value}}} and merge it as the last layer.
  YAML::Node layer_doc(YAML::NodeType::Map);
  YAML::Node cur = layer_doc;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    cur[parts[i]] = YAML::Node(YAML::NodeType::Map);
    cur.reset(cur[parts[i]]);  // re-point `cur`; plain assignment would overwrite the node
  }
  cur[parts.back()] = value;
  const Layer layer{layer_doc, where, false};
  merge(root_, layer_doc, "", *origins_, layer);
  drop_nulls(root_);
}

void Config::resolve_interpolations() {
  static const std::regex whole(R"(^\$\{([A-Za-z0-9_.\-]+)\}$)");
  static const std::regex embedded(R"(\$\{([A-Za-z0-9_.\-]+)\})");
  std::function<void(YAML::Node, const std::string&, int)> walk;
  auto lookup = [&](const std::string& ref, const std::string& at_path) {
    const YAML::Node target = this->at(ref);
    if (!target.IsDefined() || target.IsNull())
      throw ConfigError(origin(at_path) + ": " + at_path + ": ${" + ref + "} refers to a key that is not set");
    return target;
  };
  walk = [&](YAML::Node node, const std::string& path, int depth) {
    if (depth > 16) throw ConfigError(origin(path) + ": " + path + ": interpolation nests too deeply (a cycle?)");
    if (node.IsMap()) {
      for (auto kv : node) walk(kv.second, join_path(path, kv.first.as<std::string>()), depth);
    } else if (node.IsSequence()) {
      for (size_t i = 0; i < node.size(); ++i) walk(node[i], path + "[" + std::to_string(i) + "]", depth);
    } else if (node.IsScalar()) {
      const std::string s = node.Scalar();
      std::smatch m;
      if (std::regex_match(s, m, whole)) {
        const std::string ref = m[1];
        if (ref == path || path.rfind(ref + ".", 0) == 0)
          throw ConfigError(origin(path) + ": " + path + ": ${" + ref + "} refers to itself");
        YAML::Node target = YAML::Clone(lookup(ref, path));
        walk(target, ref, depth + 1);
        node = target;
      } else if (s.find("${") != std::string::npos) {
        std::string out;
        auto begin = std::sregex_iterator(s.begin(), s.end(), embedded);
        size_t last = 0;
        for (auto it = begin; it != std::sregex_iterator(); ++it) {
          YAML::Node target = YAML::Clone(lookup((*it)[1], path));
          walk(target, (*it)[1], depth + 1);
          if (!target.IsScalar())
            throw ConfigError(origin(path) + ": " + path + ": ${" + std::string((*it)[1]) +
                              "} inside a string must name a scalar");
          out += s.substr(last, it->position() - last) + target.Scalar();
          last = it->position() + it->length();
        }
        out += s.substr(last);
        node = out;
      }
    }
  };
  walk(root_, "", 0);
}

YAML::Node Config::at(const std::string& key_path) const {
  if (key_path.empty()) return root_;
  // Walk through const references so that looking up a missing key never creates it.
  const YAML::Node& croot = root_;
  YAML::Node node = croot;
  for (const auto& part : split(key_path, '.')) {
    if (!node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node& cnode = node;
    const YAML::Node next = cnode[part];
    if (!next.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
    node.reset(next);
  }
  return node;
}

bool Config::has(const std::string& key_path) const {
  const YAML::Node n = at(key_path);
  return n.IsDefined() && !n.IsNull();
}

std::string Config::origin(const std::string& key_path) const { return origin_of(origins_.get(), key_path); }

StageConfig Config::stage(const std::string& key_path) const {
  StageConfig s;
  s.node = at(key_path);
  s.key_path = key_path;
  s.origins = origins_const_;
  return s;
}

std::string Config::to_yaml() const {
  YAML::Emitter e;
  e << root_;
  return std::string(e.c_str()) + "\n";
}

}  // namespace qnav

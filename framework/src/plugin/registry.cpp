// Plugin discovery, loading (dlopen), ABI checks and creation by `type:`.
#include "qnav/plugin/registry.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>

#include "qnav/abi.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/plugin/register.hpp"

namespace fs = std::filesystem;

namespace qnav {

namespace {

// Registrations made while one library is being opened, collected by submit_registration().
struct LoadContext {
  std::vector<PluginInfo> registrations;
  std::vector<int> rejected_abis;
};

struct LoadedLibrary {
  std::string path;
  std::vector<PluginInfo> registrations;
  std::string error;  // empty when loaded and accepted
};

std::recursive_mutex& load_mutex() {
  static std::recursive_mutex m;
  return m;
}
LoadContext*& current_load() {
  static LoadContext* ctx = nullptr;
  return ctx;
}
// Registrations from code not loaded through the registry (a plugin linked into a program).
std::vector<PluginInfo>& builtin_registrations() {
  static std::vector<PluginInfo> regs;
  return regs;
}
// dlopen runs a library's static initialisers only once per process, so what each library
// registered is kept here and shared by every registry instance.
std::map<std::string, LoadedLibrary>& library_cache() {
  static std::map<std::string, LoadedLibrary> cache;
  return cache;
}

const LoadedLibrary& load_library(const fs::path& file) {
  std::lock_guard<std::recursive_mutex> lock(load_mutex());
  const std::string key = fs::weakly_canonical(file).string();
  auto it = library_cache().find(key);
  if (it != library_cache().end()) return it->second;

  LoadedLibrary lib;
  lib.path = key;
  LoadContext ctx;
  struct CurrentLoad {  // restores the previous context however dlopen returns
    LoadContext* previous;
    explicit CurrentLoad(LoadContext* c) : previous(current_load()) { current_load() = c; }
    ~CurrentLoad() { current_load() = previous; }
  };
  void* handle = nullptr;
  {
    const CurrentLoad scope(&ctx);
    dlerror();
    // RTLD_NODELETE: the code stays mapped for the life of the process, so no plugin object
    // can outlive it, whatever the destruction order at exit.
    handle = dlopen(key.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
  }
  if (!handle) {
    const char* err = dlerror();
    lib.error = err ? err : "dlopen failed";
  } else if (!ctx.rejected_abis.empty()) {
    lib.error = "built against qnav plugin ABI version " + std::to_string(ctx.rejected_abis.front()) +
                ", but this qnav (" + version_string() + ") has ABI version " + std::to_string(QNAV_ABI_VERSION) +
                "; rebuild the plugin against this qnav";
  } else {
    for (auto& r : ctx.registrations) r.library = key;
    lib.registrations = std::move(ctx.registrations);
  }
  return library_cache().emplace(key, std::move(lib)).first->second;
}

std::vector<std::string> split_path_list(const char* text) {
  std::vector<std::string> out;
  if (!text) return out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ':'))
    if (!item.empty()) out.push_back(item);
  return out;
}

fs::path libqnav_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&default_plugin_folders), &info) && info.dli_fname)
    return fs::weakly_canonical(fs::path(info.dli_fname)).parent_path();
  return {};
}

}  // namespace

namespace detail {
void submit_registration(int abi, PluginInfo&& info) {
  std::lock_guard<std::recursive_mutex> lock(load_mutex());
  LoadContext* ctx = current_load();
  if (abi != QNAV_ABI_VERSION) {
    // Do not touch `info`: its layout is that of another ABI version.
    if (ctx) ctx->rejected_abis.push_back(abi);
    return;
  }
  if (ctx) ctx->registrations.push_back(std::move(info));
  else builtin_registrations().push_back(std::move(info));
}
}  // namespace detail

std::vector<fs::path> default_plugin_folders() {
  std::vector<fs::path> folders;
  const fs::path lib = libqnav_dir();
  if (!lib.empty()) folders.push_back(lib / "qnav" / "plugins");
#ifdef QNAV_INSTALL_PLUGIN_DIR
  const fs::path installed(QNAV_INSTALL_PLUGIN_DIR);
  if (std::find(folders.begin(), folders.end(), installed) == folders.end()) folders.push_back(installed);
#endif
  return folders;
}

struct PluginRegistry::State {
  std::vector<PluginInfo> plugins;
  std::vector<LoadFailure> failures;
  std::vector<Shadowed> shadowed;
  std::vector<std::string> libraries;
};

PluginRegistry::PluginRegistry(std::vector<fs::path> folders, bool use_default_folders)
    : folders_(std::move(folders)), state_(std::make_unique<State>()) {
  if (use_default_folders)
    for (const auto& f : default_plugin_folders())
      if (std::find(folders_.begin(), folders_.end(), f) == folders_.end()) folders_.push_back(f);
}

PluginRegistry::~PluginRegistry() = default;

PluginRegistry& PluginRegistry::global() {
  static PluginRegistry registry = [] {
    std::vector<fs::path> folders;
    for (const auto& f : split_path_list(std::getenv("QNAV_PLUGIN_PATH"))) folders.emplace_back(f);
    return PluginRegistry(std::move(folders), true);
  }();
  return registry;
}

void PluginRegistry::ensure_loaded() const {
  std::call_once(loaded_, [this] {
    State& s = *state_;
    auto add = [&s](const PluginInfo& info) {
      for (const auto& existing : s.plugins)
        if (existing.stage == info.stage && existing.type == info.type) {
          if (existing.library != info.library)
            s.shadowed.push_back({info.stage, info.type, info.library, existing.library});
          return;
        }
      s.plugins.push_back(info);
    };
    {
      std::lock_guard<std::recursive_mutex> lock(load_mutex());
      for (const auto& info : builtin_registrations()) add(info);
    }
    std::set<std::string> seen;
    for (const auto& folder : folders_) {
      std::error_code ec;
      if (!fs::is_directory(folder, ec)) continue;
      std::vector<fs::path> files;
      for (const auto& entry : fs::directory_iterator(folder, ec))
        // Only qnav_*.so: a folder on QNAV_PLUGIN_PATH may hold other libraries too.
        if (entry.path().extension() == ".so" && entry.path().filename().string().rfind("qnav_", 0) == 0 &&
            (entry.is_regular_file(ec) || entry.is_symlink(ec)))
          files.push_back(entry.path());
      std::sort(files.begin(), files.end());
      for (const auto& file : files) {
        const LoadedLibrary& lib = load_library(file);
        if (!seen.insert(lib.path).second) continue;
        if (!lib.error.empty()) {
          s.failures.push_back({lib.path, lib.error});
          continue;
        }
        s.libraries.push_back(lib.path);
        for (const auto& info : lib.registrations) add(info);
      }
    }
    std::sort(s.plugins.begin(), s.plugins.end(), [](const PluginInfo& a, const PluginInfo& b) {
      return std::tie(a.stage, a.type) < std::tie(b.stage, b.type);
    });
  });
}

std::vector<const PluginInfo*> PluginRegistry::list(const std::string& stage) const {
  ensure_loaded();
  std::vector<const PluginInfo*> out;
  for (const auto& p : state_->plugins)
    if (stage.empty() || p.stage == stage) out.push_back(&p);
  return out;
}

const PluginInfo* PluginRegistry::find(const std::string& stage, const std::string& type) const {
  ensure_loaded();
  for (const auto& p : state_->plugins)
    if (p.stage == stage && p.type == type) return &p;
  return nullptr;
}

std::vector<const PluginInfo*> PluginRegistry::find_type(const std::string& type) const {
  ensure_loaded();
  std::vector<const PluginInfo*> out;
  for (const auto& p : state_->plugins)
    if (p.type == type) out.push_back(&p);
  return out;
}

const std::vector<PluginRegistry::LoadFailure>& PluginRegistry::failures() const {
  ensure_loaded();
  return state_->failures;
}

const std::vector<PluginRegistry::Shadowed>& PluginRegistry::shadowed() const {
  ensure_loaded();
  return state_->shadowed;
}

std::vector<std::string> PluginRegistry::libraries() const {
  ensure_loaded();
  return state_->libraries;
}

std::string PluginRegistry::unknown_type_message(const std::string& stage, const std::string& type) const {
  std::ostringstream os;
  os << "unknown " << stage << " type '" << type << "'";
  std::vector<std::string> names;
  for (const auto* p : list(stage)) names.push_back(p->type);
  const std::string guess = closest_match(type, names);
  if (!guess.empty()) os << " (did you mean '" << guess << "'?)";
  for (const auto* other : find_type(type))
    os << "\n  note: '" << type << "' is a " << other->stage << " plugin, not a " << stage << " plugin";
  os << "\n  available " << stage << " types:";
  if (names.empty()) os << " none";
  for (const auto* p : list(stage))
    os << "\n    " << p->type << "  (" << (p->library.empty() ? "built in" : fs::path(p->library).filename().string())
       << ")";
  os << "\n  folders searched (QNAV_PLUGIN_PATH, then the default folders):";
  for (const auto& f : folders_) os << "\n    " << f.string() << (fs::is_directory(f) ? "" : "  (does not exist)");
  if (!failures().empty()) {
    os << "\n  libraries that failed to load (the type may be in one of them):";
    for (const auto& f : failures()) os << "\n    " << f.library << ": " << f.reason;
  }
  return os.str();
}

Params PluginRegistry::validate(const std::string& stage, const StageConfig& config, const PluginInfo** out_info) const {
  const std::string where = config.origin() + ": " + config.key_path;
  if (!config.node.IsDefined() || config.node.IsNull())
    throw ConfigError(where + ": no " + stage + " is configured");
  if (!config.node.IsMap())
    throw ConfigError(where + ": expected a map with 'type:' naming a " + stage + " plugin");
  const YAML::Node type_node = config.node["type"];
  if (type_node && !type_node.IsNull() && !type_node.IsScalar()) {
    YAML::Emitter e;
    e << YAML::Flow << type_node;
    throw ConfigError(config.origin("type") + ": " + config.child_path("type") + ": must be a plugin type name, got " +
                      e.c_str());
  }
  if (!type_node || !type_node.IsScalar() || type_node.Scalar().empty()) {
    std::string names;
    for (const auto* p : list(stage)) names += (names.empty() ? "" : ", ") + p->type;
    throw ConfigError(where + ": missing 'type:' (available " + stage + " types: " + (names.empty() ? "none" : names) +
                      ")");
  }
  const std::string type = type_node.Scalar();
  const PluginInfo* info = find(stage, type);
  if (!info) throw PluginError(config.origin("type") + ": " + config.child_path("type") + ": " + unknown_type_message(stage, type));

  bool oracle = false;
  if (const YAML::Node o = config.node["oracle"]) {
    if (!o.IsScalar() || !YAML::convert<bool>::decode(o, oracle))
      throw ConfigError(config.origin("oracle") + ": " + config.child_path("oracle") + ": value '" +
                        (o.IsScalar() ? o.Scalar() : std::string("?")) + "' is not a boolean");
  }
  if (info->oracle && !oracle)
    throw ConfigError(config.origin("type") + ": " + config.key_path + ": type '" + type +
                      "' reads simulator ground truth; declare it with 'oracle: true' on this stage");
  if (out_info) *out_info = info;
  const ParamList specs = info->parameters();
  Params params = validate_params(config.node, specs, config.key_path, config.origins, {"type", "oracle"});
  // Nested plugins (e.g. a stop criterion's matcher) are checked now too, so a config that
  // passes `qnav config show` cannot fail later on a nested key.
  for (const auto& spec : specs)
    if (spec.type == ParamType::plugin) validate(spec.stage, params.get<StageConfig>(spec.name));
  return params;
}

Plugin* PluginRegistry::create_plugin(const std::string& stage, const StageConfig& config, const Settings& settings,
                                      const GroundTruth* ground_truth) const {
  const PluginInfo* info = nullptr;
  const Params params = validate(stage, config, &info);
  PluginContext ctx;
  ctx.settings = &settings;
  ctx.registry = this;
  ctx.key_path = config.key_path;
  // Ground truth reaches only a type registered as an oracle whose config also says so.
  ctx.oracle = info->oracle && config.node["oracle"] && config.node["oracle"].as<bool>();
  ctx.ground_truth = ctx.oracle ? ground_truth : nullptr;
  try {
    return info->factory(params, ctx);
  } catch (const Error&) {
    throw;  // already names its key path
  } catch (const std::exception& e) {
    throw PluginError(config.origin() + ": " + config.key_path + ": creating " + stage + " '" + info->type + "' (" +
                      (info->library.empty() ? std::string("built in") : info->library) + ") failed: " + e.what());
  }
}

}  // namespace qnav

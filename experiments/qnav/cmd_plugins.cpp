// qnav plugins [--stage STAGE] [--describe TYPE]
#include <algorithm>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "qnav/pipeline.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/reference.hpp"

namespace qnav::cli {

void help_plugins() {
  std::cout << "usage: qnav plugins [--stage STAGE] [--describe TYPE]\n\n"
               "Lists every plugin type found, grouped by stage, with the .so it came from, then the\n"
               "folders searched and any library that failed to load.\n\n"
               "  --stage STAGE     only this stage (e.g. feature_matcher)\n"
               "  --describe TYPE   print TYPE's parameters: type, default, allowed values, doc\n";
}

int run_plugins(const Args& args) {
  std::string stage, describe;
  for (size_t i = 0; i < args.size(); ++i) {
    if ((args[i] == "--stage" || args[i] == "--describe") && i + 1 < args.size()) {
      (args[i] == "--stage" ? stage : describe) = args[i + 1];
      ++i;
    } else {
      return usage_error("plugins: unexpected argument '" + args[i] + "'", help_plugins);
    }
  }
  const PluginRegistry& registry = PluginRegistry::global();
  if (!describe.empty()) {
    auto matches = registry.find_type(describe);
    if (!stage.empty())
      matches.erase(std::remove_if(matches.begin(), matches.end(), [&](const PluginInfo* p) { return p->stage != stage; }),
                    matches.end());
    if (matches.empty()) {
      std::string msg = "no plugin type '" + describe + "'";
      for (const auto& slot : pipeline_slots())
        if (stage.empty() || slot.stage == stage) msg += "\n" + registry.unknown_type_message(slot.stage, describe);
      return fail(msg);
    }
    for (const auto* p : matches) std::cout << describe_plugin_text(*p);
    return 0;
  }
  std::vector<std::string> stages;
  for (const auto& slot : pipeline_slots()) stages.push_back(slot.stage);
  if (!stage.empty() && std::find(stages.begin(), stages.end(), stage) == stages.end()) {
    std::string list;
    for (const auto& s : stages) list += (list.empty() ? "" : ", ") + s;
    return fail("unknown stage '" + stage + "'; stages: " + list);
  }
  for (const auto& s : stages) {
    if (!stage.empty() && s != stage) continue;
    const auto plugins = registry.list(s);
    std::cout << s << ":" << (plugins.empty() ? " (none)" : "") << "\n";
    for (const auto* p : plugins)
      std::cout << "  " << p->type << std::string(p->type.size() < 22 ? 22 - p->type.size() : 1, ' ')
                << std::filesystem::path(p->library).filename().string() << (p->oracle ? "  [oracle]" : "") << "  "
                << p->description << "\n";
  }
  std::cout << "\nfolders searched:\n";
  for (const auto& f : registry.folders())
    std::cout << "  " << f.string() << (std::filesystem::is_directory(f) ? "" : "  (does not exist)") << "\n";
  for (const auto& s : registry.shadowed())
    std::cout << "shadowed: " << s.stage << "/" << s.type << " in " << s.library << " (kept " << s.kept_library << ")\n";
  if (!registry.failures().empty()) {
    std::cout << "\nlibraries that failed to load:\n";
    for (const auto& f : registry.failures()) std::cout << "  " << f.library << ": " << f.reason << "\n";
  }
  return 0;
}

}  // namespace qnav::cli

// qnav config show CONFIG [key=value ...] [--origins]; qnav pipeline CONFIG [key=value ...]
#include <algorithm>
#include <iostream>

#include "commands.hpp"
#include "qnav/config/config.hpp"
#include "qnav/pipeline.hpp"

namespace qnav::cli {

void help_config() {
  std::cout << "usage: qnav config show CONFIG [key.path=value ...] [--origins]\n\n"
               "Composes CONFIG (its defaults: chain, then the overrides), checks every section and\n"
               "every stage's parameters against their declarations, and prints the merged YAML.\n"
               "Exits 1 with a message naming file, line, key path and value on any error.\n\n"
               "  --origins   also print, for every key, the file and line (or override) that set it\n\n"
               "Overrides are YAML values: camera.width=128, pipeline.stop_criterion=null,\n"
               "pipeline.stop_criterion.count=matches, task.step_limit=50, seed=3, a.list=[1,2].\n";
}

int run_config(const Args& args) {
  if (args.empty() || args[0] != "show")
    return usage_error(args.empty() ? "config: missing subcommand 'show'" : "config: unknown subcommand '" + args[0] + "'",
                       help_config);
  Args rest(args.begin() + 1, args.end());
  bool origins = false;
  rest.erase(std::remove_if(rest.begin(), rest.end(), [&](const std::string& a) { return a == "--origins" && (origins = true); }),
             rest.end());
  std::string file, error;
  std::vector<std::string> overrides;
  if (!split_config_args(rest, file, overrides, error)) return usage_error("config show: " + error, help_config);
  const Config config = Config::load(file, overrides);
  Pipeline::check(config, PluginRegistry::global());
  std::cout << "# composed from: ";
  for (size_t i = 0; i < config.files().size(); ++i) std::cout << (i ? ", " : "") << config.files()[i];
  std::cout << "\n";
  for (const auto& o : overrides) std::cout << "# override: " << o << "\n";
  std::cout << config.to_yaml();
  if (origins) {
    std::cout << "\n# origins\n";
    for (const auto& [key, where] : *config.origins())
      if (!key.empty()) std::cout << "# " << key << " <- " << where << "\n";
  }
  return 0;
}

void help_pipeline() {
  std::cout << "usage: qnav pipeline CONFIG [key.path=value ...]\n\n"
               "Composes and checks CONFIG, creates every stage it names through the plugin registry\n"
               "and prints the loaded pipeline: slot, plugin type, stage interface, source .so and the\n"
               "effective parameters (defaults filled in).\n";
}

int run_pipeline(const Args& args) {
  std::string file, error;
  std::vector<std::string> overrides;
  if (!split_config_args(args, file, overrides, error)) return usage_error("pipeline: " + error, help_pipeline);
  const Config config = Config::load(file, overrides);
  const auto owned = Pipeline::build(config, PluginRegistry::global());
  const Pipeline& pipeline = *owned;
  std::cout << "config: " << file << "\n";
  std::cout << "camera: " << pipeline.settings.camera.width << "x" << pipeline.settings.camera.height << ", "
            << pipeline.settings.camera.hfov_deg << "x" << pipeline.settings.camera.vfov_deg << " deg FOV; map "
            << pipeline.settings.map.resolution << " m; step limit " << pipeline.settings.task.step_limit
            << "; success within " << pipeline.settings.task.success_distance << " m; seed " << pipeline.settings.seed
            << "\n";
  std::cout << describe_pipeline(pipeline.entries);
  std::cout << pipeline.entries.size() << " stage(s) created\n";
  return 0;
}

}  // namespace qnav::cli

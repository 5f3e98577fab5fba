// What `qnav train` and `qnav train-stop` share: the train split and its pipeline, and opening
// a trainer library (LibTorch inside) only when a trainer runs.
#include <dlfcn.h>

#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "qnav/config/config.hpp"
#include "qnav/episode_io.hpp"
#include "qnav/pipeline.hpp"

namespace fs = std::filesystem;

namespace qnav::cli {

int prepare_training(const std::string& command, const Args& rest, const std::string& slot_override,
                     void (*help)(), TrainingSetup& out) {
  std::string error;
  if (!split_config_args(rest, out.file, out.overrides, error)) return usage_error(command + ": " + error, help);
  for (const auto& ov : out.overrides)
    if (ov.rfind("dataset.split=", 0) == 0 && ov != "dataset.split=train")
      return fail(command + ": '" + ov + "': trainers run on the train split only (test scenes are never trained on)");
  out.overrides.push_back("dataset.split=train");
  // The stage being trained may not have a checkpoint yet.
  out.overrides.push_back(slot_override);
  out.config = std::make_unique<Config>(Config::load(out.file, out.overrides));
  out.pipeline = Pipeline::build(*out.config, PluginRegistry::global());
  if (!out.pipeline->environment) return fail("pipeline.environment: 'qnav " + command + "' needs an environment");
  const Settings& s = out.pipeline->settings;
  out.dataset_dir = dataset_dir(s.dataset.root, out.pipeline->environment->dataset_name(), "train");
  if (!fs::exists(out.dataset_dir / "episodes.json")) {
    std::cout << command << ": no train split at " << out.dataset_dir.string() << "; generating it\n";
    Args dataset_args{out.file};
    dataset_args.insert(dataset_args.end(), out.overrides.begin(), out.overrides.end());
    if (const int rc = run_dataset(dataset_args); rc != 0) return rc;
  }
  const std::string why = load_matching_dataset(out.dataset_dir, out.file, *out.config, s, out.dataset);
  if (!why.empty()) return fail(why);
  return 0;
}

void* open_trainer_symbol(const std::string& command, const char* library, const char* symbol, std::string& error) {
  // Opened here only, never at qnav's start; it stays loaded until exit (torch keeps static
  // state that must not be unloaded).
  void* lib = dlopen(library, RTLD_NOW | RTLD_LOCAL);
  if (!lib) {
    error = command + ": cannot open " + library + ": " + dlerror();
    return nullptr;
  }
  void* entry = dlsym(lib, symbol);
  if (!entry) error = command + ": " + library + " has no " + symbol;
  return entry;
}

}  // namespace qnav::cli

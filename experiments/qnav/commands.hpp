#pragma once
// Subcommands of the `qnav` tool. Each takes its arguments after the subcommand name and
// returns the process exit code: 0 success, 1 failure (a clear message on stderr), 2 usage.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "qnav/config/config.hpp"
#include "qnav/episode_io.hpp"
#include "qnav/pipeline.hpp"

namespace qnav {
class Config;
struct Settings;
struct Dataset;
}  // namespace qnav

namespace qnav::cli {

using Args = std::vector<std::string>;

struct Command {
  const char* name;
  const char* summary;
  int (*run)(const Args& args);
  void (*help)();
};

int run_plugins(const Args& args);
void help_plugins();
int run_config(const Args& args);
void help_config();
int run_pipeline(const Args& args);
void help_pipeline();
int run_docs(const Args& args);
void help_dataset();
int run_dataset(const Args& args);
void help_eval();
int run_eval(const Args& args);
// The worker process of `qnav eval` (eval.workers): hidden from the help, started by run_eval.
int run_eval_worker(const Args& args);
// The folder `qnav eval FILE` writes into without --out: eval.out, else results/<file's stem>.
std::string eval_results_folder(const std::string& file, const Settings& settings);
void help_table();
int run_table(const Args& args);
void help_merge();
int run_merge(const Args& args);
void help_compare();
int run_compare(const Args& args);
void help_explore();
int run_explore(const Args& args);
void help_perception();
int run_perception(const Args& args);
void help_docs();
void help_train_stop();
int run_train_stop(const Args& args);
void help_train();
int run_train(const Args& args);
void help_average_policy();
int run_average_policy(const Args& args);

// Helpers shared by the subcommands.
bool wants_help(const Args& args);
// Splits "CONFIG key=value ..." into the config path and the overrides; false on bad usage.
bool split_config_args(const Args& args, std::string& config, std::vector<std::string>& overrides, std::string& error);
// Reads the dataset in `dir` and says why it was not made with this config ("" when it was);
// defined in cmd_run.cpp.
std::string load_matching_dataset(const std::filesystem::path& dir, const std::string& file, const Config& config,
                                  const Settings& settings, Dataset& dataset);
// The train split a trainer runs on (`qnav train`, `qnav train-stop`): "CONFIG key=value ..."
// in `rest` composed with dataset.split=train and `slot_override` (the stage being trained,
// which may have no checkpoint yet), its pipeline, and the dataset, generated first when
// missing. Returns 0, else the exit code (the error printed); defined in training_setup.cpp.
struct TrainingSetup {
  std::string file;
  std::vector<std::string> overrides;
  std::unique_ptr<Config> config;
  std::unique_ptr<Pipeline> pipeline;
  std::filesystem::path dataset_dir;
  Dataset dataset;
};
int prepare_training(const std::string& command, const Args& rest, const std::string& slot_override, void (*help)(),
                     TrainingSetup& out);
// dlopen(library) and dlsym(symbol): the trainer's entry function; null with `error` set when
// either is missing.
void* open_trainer_symbol(const std::string& command, const char* library, const char* symbol, std::string& error);
// The trainer library's entry table (the entry function called): null with `error` set when the
// library, the symbol or the table is missing. `has_trainer` says whether the table is usable.
template <class Entry, class Check>
const Entry* open_trainer_entry(const std::string& command, const char* library, const char* symbol, Check has_trainer,
                                std::string& error) {
  using EntryFn = const Entry* (*)();
  const auto entry_fn = reinterpret_cast<EntryFn>(open_trainer_symbol(command, library, symbol, error));
  if (!entry_fn) return nullptr;
  const Entry* entry = entry_fn();
  if (!entry || !has_trainer(*entry)) {
    error = command + ": " + library + " has no trainer";
    return nullptr;
  }
  return entry;
}
int fail(const std::string& message);  // prints "qnav: error: ..." and returns 1
int usage_error(const std::string& message, void (*help)());  // prints the message and help, returns 2

}  // namespace qnav::cli

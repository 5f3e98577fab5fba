// qnav: run the benchmark, inspect plugins and configs. Subcommands live in cmd_*.cpp and are
// listed in one table, so later ones (dataset, eval, train, bench) are one entry each.
#include <iostream>
#include <string>

#include "commands.hpp"
#include "qnav/abi.hpp"

namespace {

using qnav::cli::Command;

const Command kCommands[] = {
    {"plugins", "list plugin types by stage, or describe one type's parameters", qnav::cli::run_plugins,
     qnav::cli::help_plugins},
    {"config", "show a composed config with overrides applied, after checking it", qnav::cli::run_config,
     qnav::cli::help_config},
    {"pipeline", "create every stage a config names and print the loaded pipeline", qnav::cli::run_pipeline,
     qnav::cli::help_pipeline},
    {"dataset", "generate a benchmark split of episodes with the config's environment", qnav::cli::run_dataset,
     qnav::cli::help_dataset},
    {"eval", "run the pipeline on a dataset: SR / SPL / CFR per difficulty, pictures", qnav::cli::run_eval,
     qnav::cli::help_eval},
    {"merge", "join the shard folders of 'qnav eval --shard K/N' into one results folder and summary",
     qnav::cli::run_merge, qnav::cli::help_merge},
    {"compare", "two results folders episode by episode: wins, losses, McNemar's test, the SPL difference",
     qnav::cli::run_compare, qnav::cli::help_compare},
    {"table", "run 'qnav eval' for several configs and tabulate them beside the paper's numbers",
     qnav::cli::run_table, qnav::cli::help_table},
    {"explore", "exploration benchmark: explored fraction against distance flown, AUC", qnav::cli::run_explore,
     qnav::cli::help_explore},
    {"perception", "detector precision and recall per category against the simulator's instance masks",
     qnav::cli::run_perception, qnav::cli::help_perception},
    {"train-stop", "train the learned Siamese stop on the train split (labels from ground truth)",
     qnav::cli::run_train_stop, qnav::cli::help_train_stop},
    {"train", "train the learned action-node policy (gnn_pointer): DAgger imitation, then PPO, on the train split",
     qnav::cli::run_train, qnav::cli::help_train},
    {"average-policy", "average the weights of gnn_pointer checkpoints of one shape (iterations of one run)",
     qnav::cli::run_average_policy, qnav::cli::help_average_policy},
    {"docs", "generate reference documentation from the parameter declarations", qnav::cli::run_docs,
     qnav::cli::help_docs},
};

void help() {
  std::cout << "usage: qnav <command> [arguments] [--help]\n\n"
               "Quadrotor Instance-Specific Image-Goal Navigation framework, version "
            << qnav::version_string() << " (plugin ABI " << qnav::abi_version()
            << ").\n\n"
               "commands:\n";
  for (const auto& c : kCommands) {
    const std::string name = c.name;
    std::cout << "  " << name << std::string(name.size() < 10 ? 10 - name.size() : 1, ' ') << c.summary << "\n";
  }
  std::cout << "\nenvironment:\n"
               "  QNAV_PLUGIN_PATH   colon-separated folders searched for plugin .so files first\n"
               "  QNAV_CONFIG_PATH   colon-separated folders searched for configs and their defaults\n\n"
               "Run 'qnav <command> --help' for a command's arguments.\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    help();
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    help();
    return 0;
  }
  if (name == "--version") {
    std::cout << "qnav " << qnav::version_string() << " (plugin ABI " << qnav::abi_version() << ")\n";
    return 0;
  }
  // A worker process of `qnav eval`, started by it with a socket on fd 3; not for people, so
  // not in the table (nor the help). It reports its own errors to the parent.
  if (name == "eval-worker") return qnav::cli::run_eval_worker(qnav::cli::Args(argv + 2, argv + argc));
  for (const auto& c : kCommands) {
    if (name != c.name) continue;
    const qnav::cli::Args args(argv + 2, argv + argc);
    if (qnav::cli::wants_help(args)) {
      c.help();
      return 0;
    }
    try {
      return c.run(args);
    } catch (const std::exception& e) {
      return qnav::cli::fail(e.what());
    }
  }
  std::cerr << "qnav: unknown command '" << name << "'\n\n";
  help();
  return 2;
}

// qnav train CONFIG [options] [key.path=value ...]: trains the learned action-node policy
// (selection_policy type 'gnn_pointer') on the train split: DAgger imitation of a privileged
// expert, then PPO (libqnav_gnn does the work; this file parses and wires); and qnav
// average-policy OUT IN...: the mean of such checkpoints' weights.
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "qnav/config/config.hpp"
#include "qnav/episode_io.hpp"
#include "qnav/gnn_policy/policy_trainer.hpp"
#include "qnav/pipeline.hpp"

namespace fs = std::filesystem;

namespace qnav::cli {

void help_train() {
  const gnn::PolicyTrainingOptions d;
  std::cout
      << "usage: qnav train CONFIG [--out DIR] [--fresh] [--scenes N] [--dagger-iterations N]\n"
         "                  [--episodes-per-iteration N] [--ppo-iterations N] [--ppo-episodes N]\n"
         "                  [--imitation-epochs N] [--validation-episodes N] [--step-limit N]\n"
         "                  [--validation-step-limit N] [--temperature M] [--expert E] [--explorer-label L]\n"
         "                  [key.path=value ...]\n\n"
         "Trains the learned action-node policy (selection_policy type 'gnn_pointer') for the config's\n"
         "perception and node generators, on the TRAIN split only (generated first when missing). The\n"
         "network's sizes come from the config's policy: section (policy.cross_layer=false trains the\n"
         "w/o Obj-to-Obs Feature Fusion ablation; policy.score_prior=true a residual on memory_greedy's\n"
         "preference), the rewards from reward: (Eq. 2). Phase 1 imitates a\n"
         "privileged expert with DAgger (its label: a softmax over each node's flight D_i plus the true\n"
         "shortest path from it to the goal's success region); phase 2\n"
         "fine-tunes with PPO. A fifth of the used train scenes is held out for validation; the\n"
         "checkpoint with the best validation SR is kept. Seeded by the config's seed; a killed run\n"
         "rerun with the same command resumes at its last finished iteration.\n\n"
         "  --out DIR                  output folder (default results/train/<config name>)\n"
         "  --fresh                    start from iteration 0 (deletes the folder's state)\n"
         "  --scenes N                 train scenes used (default "
      << d.max_scenes << ")\n"
      << "  --dagger-iterations N      imitation iterations (default " << d.dagger_iterations << ")\n"
      << "  --episodes-per-iteration N episodes per imitation iteration (default " << d.episodes_per_iteration << ")\n"
      << "  --imitation-epochs N       passes over the aggregate set per iteration (default " << d.imitation_epochs
      << ")\n"
      << "  --ppo-iterations N         PPO iterations (default " << d.ppo_iterations << ")\n"
      << "  --ppo-episodes N           episodes per PPO iteration (default " << d.ppo_episodes << ")\n"
      << "  --validation-episodes N    held-out episodes flown after each iteration (default "
      << d.validation_episodes << ")\n"
      << "  --step-limit N             decisions per training episode (default " << d.step_limit << ")\n"
      << "  --validation-step-limit N  decisions per validation episode (default: task.step_limit)\n"
      << "  --temperature M            the expert label's softmax temperature over node costs, metres (default "
      << d.temperature << "; lower teaches the expert's own choice)\n"
      << "  --expert E                 true_path (default): the true shortest-path expert at every decision;\n"
         "                             observable: memory_greedy's choice until the goal has been in view at a\n"
         "                             decision, the true-path expert after (docs/learned_policy.md)\n"
         "  --explorer-label L         with --expert observable: committed (default), memory_greedy's choice with\n"
         "                             its commitment; raw: its highest value at the decision, while the\n"
         "                             committed explorer still flies the expert's decisions\n\n"
      << "Writes DIR/gnn_pointer.pt (set pipeline.selection_policy.checkpoint to it), curves.csv,\n"
         "learning_curve.png, summary.md, every iteration's weights (iteration_N.pt), validation_episodes.txt (the\n"
         "held-out episodes, to compare iterations with qnav eval: summary.md gives the command) and the\n"
         "resumable state (samples.bin, the last iteration's optimiser, state.txt).\n";
}

int run_train(const Args& args) {
  Args rest;
  gnn::PolicyTrainingOptions o;
  std::string out;
  auto value = [&](size_t& i, const std::string& name) -> int {
    if (i + 1 >= args.size()) throw Error("train: " + name + " needs a value");
    const int v = std::stoi(args[++i]);
    if (v < 0) throw Error("train: " + name + " must be at least 0");
    return v;
  };
  try {
    for (size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (a == "--out") {
        if (i + 1 >= args.size()) return usage_error("train: --out needs a folder", help_train);
        out = args[++i];
      } else if (a == "--fresh") o.resume = false;
      else if (a == "--scenes") o.max_scenes = value(i, a);
      else if (a == "--dagger-iterations") o.dagger_iterations = value(i, a);
      else if (a == "--episodes-per-iteration") o.episodes_per_iteration = value(i, a);
      else if (a == "--imitation-epochs") o.imitation_epochs = value(i, a);
      else if (a == "--ppo-iterations") o.ppo_iterations = value(i, a);
      else if (a == "--ppo-episodes") o.ppo_episodes = value(i, a);
      else if (a == "--validation-episodes") o.validation_episodes = value(i, a);
      else if (a == "--step-limit") o.step_limit = value(i, a);
      else if (a == "--validation-step-limit") o.validation_step_limit = value(i, a);
      else if (a == "--temperature") {
        if (i + 1 >= args.size()) return usage_error("train: --temperature needs a value in metres", help_train);
        o.temperature = std::stod(args[++i]);
        if (!(o.temperature > 0.0) || !std::isfinite(o.temperature))
          return usage_error("train: --temperature must be a positive number of metres", help_train);
      }
      else if (a == "--expert") {
        if (i + 1 >= args.size()) return usage_error("train: --expert needs true_path or observable", help_train);
        o.expert = args[++i];
        if (o.expert != "true_path" && o.expert != "observable")
          return usage_error("train: --expert is true_path or observable (got '" + o.expert + "')", help_train);
      }
      else if (a == "--explorer-label") {
        if (i + 1 >= args.size()) return usage_error("train: --explorer-label needs committed or raw", help_train);
        o.explorer_label = args[++i];
        if (o.explorer_label != "committed" && o.explorer_label != "raw")
          return usage_error("train: --explorer-label is committed or raw (got '" + o.explorer_label + "')", help_train);
      }
      else rest.push_back(a);
    }
  } catch (const std::logic_error&) {
    return usage_error("train: a numeric option has a value that is not a number", help_train);
  } catch (const Error& e) {
    return usage_error(e.what(), help_train);
  }
  if (o.max_scenes < 2 || o.dagger_iterations + o.ppo_iterations < 1 || o.validation_episodes < 1 ||
      o.step_limit < 1 || (o.dagger_iterations > 0 && o.episodes_per_iteration < 1) ||
      (o.ppo_iterations > 0 && o.ppo_episodes < 1))
    return usage_error("train: --scenes must be at least 2, the iterations at least 1 in all, and the episode "
                       "counts and --step-limit at least 1",
                       help_train);
  if (o.explorer_label != "committed" && o.expert != "observable")
    return usage_error("train: --explorer-label " + o.explorer_label + " needs --expert observable", help_train);
  TrainingSetup setup;
  if (const int rc = prepare_training("train", rest, "pipeline.selection_policy={type: nearest}", help_train, setup))
    return rc;
  Pipeline& pipeline = *setup.pipeline;
  const Settings& s = pipeline.settings;
  const std::string file = setup.file;
  o.out = out.empty() ? fs::path("results") / "train" / fs::path(file).stem() : fs::path(out);
  o.seed = static_cast<std::uint64_t>(s.seed);
  o.shape.hidden = s.policy.hidden_size;
  o.shape.layers = s.policy.layers;
  o.shape.heads = s.policy.heads;
  o.shape.decoder_layers = s.policy.decoder_layers;
  o.shape.cross_layer = s.policy.cross_layer;
  o.shape.score_prior = s.policy.score_prior;
  o.reward = s.reward;
  std::string error;
  const auto* entry = open_trainer_entry<gnn::TrainerEntry>(
      "train", gnn::kTrainerLibrary, gnn::kTrainerEntrySymbol,
      [](const gnn::TrainerEntry& e) { return e.train_policy != nullptr; }, error);
  if (!entry) return fail(error);
  const gnn::PolicyTrainingReport r = entry->train_policy(pipeline, setup.dataset, setup.dataset_dir, o, std::cout);
  std::cout << "\n" << std::ifstream(o.out / "summary.md").rdbuf() << "\ncheckpoint: " << r.checkpoint.string()
            << "\nresults: " << o.out.string() << "/summary.md, curves.csv, learning_curve.png\n";
  return 0;
}

void help_average_policy() {
  std::cout << "usage: qnav average-policy OUT.pt IN.pt IN.pt [IN.pt ...]\n\n"
               "Writes the element-wise mean of the weights of gnn_pointer checkpoints of one shape (for instance\n"
               "the iteration_N.pt of one 'qnav train' run: an average over iterations, as stochastic weight\n"
               "averaging takes it). Refuses checkpoints of different shapes, naming both.\n";
}

int run_average_policy(const Args& args) {
  if (wants_help(args)) return help_average_policy(), 0;
  if (args.size() < 3) return usage_error("average-policy: an output file and at least two checkpoints", help_average_policy);
  std::vector<fs::path> in(args.begin() + 1, args.end());
  const fs::path out = args.front();
  for (const auto& f : in)
    if (fs::exists(out) && fs::exists(f) && fs::equivalent(out, f))
      return usage_error("average-policy: the output " + out.string() + " is one of the inputs", help_average_policy);
  std::string error;
  const auto* entry = open_trainer_entry<gnn::TrainerEntry>(
      "average-policy", gnn::kTrainerLibrary, gnn::kTrainerEntrySymbol,
      [](const gnn::TrainerEntry& e) { return e.average_policies != nullptr; }, error);
  if (!entry) return fail(error);
  try {
    entry->average_policies(in, out);
  } catch (const std::exception& e) {  // qnav::Error naming the file, or a filesystem error writing OUT
    return fail(std::string("average-policy: ") + e.what());
  }
  std::cout << "average of " << in.size() << " checkpoints: " << out.string() << "\n";
  return 0;
}

}  // namespace qnav::cli

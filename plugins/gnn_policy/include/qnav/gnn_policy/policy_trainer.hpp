#pragma once
// `qnav train`: the learned action-node policy, trained on the train split's scenes only.
// One decision costs a flight and its renders, so PPO from scratch does not fit a small
// machine; the trainer goes in two phases:
//   1. imitation with DAgger: iteration i flies `episodes_per_iteration` episodes with the
//      expert (expert.hpp) in control with probability beta_i = beta_decay^i (beta_0 = 1) and
//      the network's argmax otherwise; every decision is labelled with the expert's
//      distribution and added to the aggregate set, and the network is trained on all of it
//      (soft cross-entropy, and the value head on the discounted Monte-Carlo return, which
//      needs no value estimate of the network that flew);
//   2. PPO fine-tuning: `ppo_iterations` rounds of on-policy episodes sampled from π, rewards
//      of Eq. 2, GAE, clipped surrogate, value loss and entropy bonus.
// After each iteration the argmax policy flies the validation episodes (train scenes held out
// by scene id) and the checkpoint with the best validation SR (then SPL) is kept.
// The output folder resumes a killed run at the last finished iteration:
//   samples.bin           the aggregate imitation set (appended once per imitation iteration)
//   iteration_N.pt, iteration_N_adam.pt, state.txt   the state after the last finished
//                         iteration N (state.txt is written last and names N, so a kill at any
//                         moment resumes from a consistent iteration); the best one's weights
//                         are kept too
//   curves.csv            per iteration: phase, env steps, losses, train return, validation SR / SPL
//   learning_curve.png    validation SR and train return against environment steps
//   gnn_pointer.pt        the best-validated checkpoint; summary.md
// Deterministic per seed: episodes, the expert mixture and sampling draw from generators
// seeded by (seed, iteration, episode).
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "qnav/config/settings.hpp"
#include "qnav/episode_io.hpp"
#include "qnav/gnn_policy/policy_net.hpp"
#include "qnav/pipeline.hpp"

namespace qnav::gnn {

struct PolicyTrainingOptions {
  std::filesystem::path out;
  std::uint64_t seed = 0;
  NetShape shape;                   // goal_embedding is taken from the pipeline's encoder
  int max_scenes = 40;              // train scenes used (the first ones by id)
  double validation_fraction = 0.2; // of those, held out for validation (drawn with seed)
  int validation_episodes = 5;      // validation episodes flown after each iteration
  int step_limit = 60;              // decisions per training episode (a cap, for speed)
  int validation_step_limit = 0;    // decisions per validation episode (0: task.step_limit, as deployed)
  // Imitation (DAgger).
  int dagger_iterations = 4;
  int episodes_per_iteration = 10;
  double beta_decay = 0.5;          // beta_i = beta_decay^i
  int imitation_epochs = 6;         // passes over the aggregate set per iteration
  double imitation_learning_rate = 1e-3;
  double temperature = 1.0;         // the expert's softmax temperature, metres
  // The expert's label: "true_path" (the true-path expert at every decision) or "observable"
  // (memory_greedy's choice until the goal has been in view at a decision, the true-path expert
  // after; rollout.hpp).
  std::string expert = "true_path";
  // With expert "observable": "committed" labels memory_greedy's choice, commitment included
  // (stop 26); "raw" labels its highest value at the decision (commit off) while the committed
  // explorer flies the decisions the expert controls (rollout.hpp, exploration_label).
  std::string explorer_label = "committed";
  // PPO.
  int ppo_iterations = 1;
  int ppo_episodes = 8;
  int ppo_epochs = 4;
  double ppo_learning_rate = 2e-4;
  PpoOptions ppo;
  double gamma = 0.99, lambda = 0.95;
  double value_coefficient = 0.5;
  int batch_size = 32;
  RewardSettings reward;
  bool resume = true;
};

struct IterationLog {
  std::string phase;  // "imitation" or "ppo"
  int iteration = 0;
  long env_steps = 0;  // decisions flown so far (training episodes only)
  int episodes = 0;    // training episodes so far
  double beta = 0.0;
  double train_return = 0.0, train_success = 0.0;
  double policy_loss = 0.0, value_loss = 0.0, entropy = 0.0;
  double validation_sr = 0.0, validation_spl = 0.0, validation_return = 0.0;
  double wall_seconds = 0.0;  // of this iteration
};

struct PolicyTrainingReport {
  std::vector<IterationLog> curve;
  std::vector<std::string> train_scenes, validation_scenes;
  int best_iteration = -1;
  double best_sr = 0.0, best_spl = 0.0;
  std::filesystem::path checkpoint;
  int iterations_resumed = 0;
};

PolicyTrainingReport train_policy(Pipeline& pipeline, const Dataset& dataset, const std::filesystem::path& dataset_dir,
                                  const PolicyTrainingOptions& options, std::ostream& log);

// The scenes held out for validation: `fraction` of the distinct scene ids (at least one),
// drawn with `seed`.
std::vector<std::string> pick_validation_scenes(const std::vector<std::string>& scenes, double fraction,
                                                std::uint64_t seed);

// How the qnav command reaches train_policy: it opens libqnav_gnn with dlopen only for
// `qnav train`, so other commands start without LibTorch.
struct TrainerEntry {
  PolicyTrainingReport (*train_policy)(Pipeline&, const Dataset&, const std::filesystem::path&,
                                       const PolicyTrainingOptions&, std::ostream&) = nullptr;
  // `qnav average-policy`: PolicyNet::average of `in`, saved to `out`.
  void (*average_policies)(const std::vector<std::filesystem::path>& in, const std::filesystem::path& out) = nullptr;
};
constexpr const char* kTrainerLibrary = "libqnav_gnn.so";
constexpr const char* kTrainerEntrySymbol = "qnav_gnn_trainer_entry";

}  // namespace qnav::gnn

extern "C" const qnav::gnn::TrainerEntry* qnav_gnn_trainer_entry();

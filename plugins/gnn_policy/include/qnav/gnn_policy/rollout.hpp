#pragma once
// One training episode (trainer only): the navigation loop runs with a RolloutPolicy in the
// selection slot. At each decision it reads the graph the learned policy would read, asks the
// privileged expert (ground truth) for its label, lets the behaviour policy choose (the expert
// with probability beta, as DAgger mixes; else the network, by argmax or by sampling) and keeps
// the decision as a Sample (a decision whose every reselection failed to plan stays one, with
// the slack penalty as its reward). After the episode the rewards of Eq. 2 (the paper's reward
// equation, labelled eq2 in its source) are filled in:
//   r_t = r^g_t + ω_d (d_{t-1} - d_t) - ω_s,
// with d_t the true shortest-path length from the pose to the goal's success region and r^g
// the goal reward on a successful last decision.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "qnav/config/settings.hpp"
#include "qnav/episode_io.hpp"
#include "qnav/gnn_policy/policy_net.hpp"
#include "qnav/pipeline.hpp"
#include "qnav/stages/selection_policy.hpp"

namespace qnav::gnn {

enum class Behaviour { argmax, sample };

struct RolloutOptions {
  double beta = 0.0;         // probability of flying the expert's choice (DAgger's mixture)
  Behaviour behaviour = Behaviour::argmax;
  double temperature = 1.0;  // the expert label's softmax temperature, metres
  int step_limit = 150;      // decisions flown at most (a training cap)
  // The step feature's scale: the deployed episode's limit (task.step_limit), whatever the
  // training cap, so the policy reads step t the same in training and in use.
  int graph_step_limit = 150;
  RewardSettings reward;
  double gamma = 0.99, lambda = 0.95;  // discount and GAE
  bool label = true;         // ask the expert for its label at every decision (false: beta must be 0)
  // Not null: the "observable" expert. Until the goal has been in view at a decision (ground
  // truth: at least min_visible_pixels of it), the label is this policy's choice (one-hot), and
  // the true-path expert's only after. The true-path expert knows where an unseen goal is, which
  // nothing the policy reads can tell it, so imitating it while exploring teaches a hedge
  // between directions; a hand-written explorer's choice is a function of what the policy reads.
  // Not owned; reset with each episode; it sees every decision, so its own commitment holds.
  SelectionPolicy* exploration_expert = nullptr;
  // Not null (with exploration_expert): before the goal is seen the label is this policy's
  // choice instead, while exploration_expert still flies the decisions the expert controls.
  // The trainer's `--explorer-label raw` puts memory_greedy without its commitment here: a
  // committed explorer keeps its last node in about half of its decisions, a choice that
  // depends on its own history, which nothing the policy reads shows; the preference at this
  // decision is a function of the graph, and the deployed plugin commits by itself.
  SelectionPolicy* exploration_label = nullptr;
};

struct EpisodeRollout {
  std::string episode_id, scene_id;
  std::vector<Sample> samples;   // one per decision, rewards in `rewards`
  std::vector<float> rewards;
  std::vector<float> returns;    // discounted Monte-Carlo returns (no value estimate in them)
  bool truncated = false;        // ended by a budget (step or flight time), not by a stop or a failure
  bool success = false;
  double spl = 0.0;
  double episode_return = 0.0;
  std::string termination;
  int expert_decisions = 0;      // decisions the expert flew
};

// The selection slot during a rollout.
class RolloutPolicy final : public SelectionPolicy {
 public:
  RolloutPolicy(const PolicyNet& net, const GroundTruth& truth, const RolloutOptions& options, std::uint64_t seed);
  void reset() override;
  int select(const SelectionInput& input) override;
  // Samples of the episode so far; distances d_t at each sample's decision.
  std::vector<Sample>& samples() { return samples_; }
  const std::vector<double>& distances() const { return distances_; }
  int expert_decisions() const { return expert_decisions_; }

 private:
  const PolicyNet& net_;
  const GroundTruth& truth_;
  RolloutOptions options_;
  std::mt19937_64 rng_;
  std::vector<Sample> samples_;
  std::vector<double> distances_;
  std::vector<int> steps_;
  std::vector<bool> by_expert_;
  int expert_decisions_ = 0;
  bool goal_seen_ = false;  // the observable expert's switch
};

// Runs `episode` with the pipeline (its selection slot is borrowed for the episode and given
// back), judges it with ground truth and fills rewards, returns and GAE advantages. A
// budget's cut-off is not an end: GAE bootstraps with the last decision's value estimate.
EpisodeRollout run_rollout(Pipeline& pipeline, const Episode& episode, const std::filesystem::path& dataset_dir,
                           const PolicyNet& net, const RolloutOptions& options, std::uint64_t seed);

// Fills Sample::ret and Sample::advantage of one episode from its rewards by GAE(γ, λ). After
// the last decision the value is `bootstrap`: 0 when the episode ended (a stop, a collision),
// an estimate of V when a budget cut it off.
void fill_advantages(std::vector<Sample>& samples, const std::vector<float>& rewards, double gamma, double lambda,
                     double bootstrap = 0.0);

}  // namespace qnav::gnn

#include "qnav/gnn_policy/rollout.hpp"

#include <algorithm>
#include <cmath>

#include "qnav/error.hpp"
#include "qnav/evaluation/evaluator.hpp"
#include "qnav/gnn_policy/expert.hpp"
#include "qnav/gnn_policy/policy_graph.hpp"
#include "qnav/navigation/navigator.hpp"

namespace qnav::gnn {

RolloutPolicy::RolloutPolicy(const PolicyNet& net, const GroundTruth& truth, const RolloutOptions& options,
                             std::uint64_t seed)
    : net_(net), truth_(truth), options_(options), rng_(seed) {}

void RolloutPolicy::reset() {
  samples_.clear();
  distances_.clear();
  steps_.clear();
  by_expert_.clear();
  expert_decisions_ = 0;
  goal_seen_ = false;
  if (options_.exploration_expert) options_.exploration_expert->reset();
  if (options_.exploration_label) options_.exploration_label->reset();
}

int RolloutPolicy::select(const SelectionInput& in) {
  if (!in.nodes || in.nodes->empty()) return -1;
  // A reselection within one decision (the planner found no path to the last choice)
  // replaces that decision's sample: the last choice of a decision is its transition.
  if (!steps_.empty() && steps_.back() == in.step) {
    expert_decisions_ -= by_expert_.back() ? 1 : 0;
    samples_.pop_back();
    distances_.pop_back();
    steps_.pop_back();
    by_expert_.pop_back();
  }
  GraphOptions go;
  go.step_limit = options_.graph_step_limit;
  go.goal_embedding = net_.shape().goal_embedding;
  go.score_prior = net_.shape().score_prior;
  Sample s;
  s.graph = build_policy_graph(in, go);
  const PolicyOutput out = net_.evaluate(s.graph);
  for (float p : out.probabilities)
    if (!std::isfinite(p)) throw Error("gnn policy: the network gave a probability that is not finite");
  // The explorer sees every decision (its commitment follows its own choices), labelled or not.
  int explorer = -1, explorer_label = -1;
  if (options_.exploration_expert) {
    goal_seen_ = goal_seen_ || truth_.visible_pixels(truth_.goal_instance(), in.pose) >= truth_.min_visible_pixels();
    explorer = options_.exploration_expert->select(in);
    explorer_label = options_.exploration_label ? options_.exploration_label->select(in) : explorer;
  }
  const int offered = static_cast<int>(in.nodes->size());
  const bool explorer_labels = options_.exploration_expert && !goal_seen_ && explorer_label >= 0 && explorer_label < offered;
  if (options_.label) {
    if (explorer_labels) {
      s.expert.assign(in.nodes->size(), 0.0f);
      s.expert[explorer_label] = 1.0f;
    } else {
      s.expert = expert_distribution(expert_costs(*in.nodes, in.pose, truth_), options_.temperature);
    }
  }
  s.value = out.value;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const bool expert = !s.expert.empty() && unit(rng_) < options_.beta;
  int choice = 0;
  if (expert) {
    // The explorer flies its own (committed) choice even where the label is its preference.
    choice = explorer_labels && explorer >= 0 && explorer < offered
                 ? explorer
                 : static_cast<int>(std::max_element(s.expert.begin(), s.expert.end()) - s.expert.begin());
  } else if (options_.behaviour == Behaviour::sample) {
    std::discrete_distribution<int> pick(out.probabilities.begin(), out.probabilities.end());
    choice = pick(rng_);
  } else {
    choice = static_cast<int>(std::max_element(out.probabilities.begin(), out.probabilities.end()) -
                              out.probabilities.begin());
  }
  s.action = choice;
  s.log_prob = static_cast<float>(std::log(std::max(1e-12f, out.probabilities[choice])));
  samples_.push_back(std::move(s));
  distances_.push_back(true_distance(truth_, in.pose.position));
  steps_.push_back(in.step);
  by_expert_.push_back(expert);
  expert_decisions_ += expert ? 1 : 0;
  return choice;
}

void fill_advantages(std::vector<Sample>& samples, const std::vector<float>& rewards, double gamma, double lambda,
                     double bootstrap) {
  double next_value = bootstrap, gae = 0.0;
  for (int k = static_cast<int>(samples.size()) - 1; k >= 0; --k) {
    const double delta = rewards[k] + gamma * next_value - samples[k].value;
    gae = delta + gamma * lambda * gae;
    samples[k].advantage = static_cast<float>(gae);
    samples[k].ret = static_cast<float>(gae + samples[k].value);
    next_value = samples[k].value;
  }
}

EpisodeRollout run_rollout(Pipeline& pipeline, const Episode& episode, const std::filesystem::path& dataset_dir,
                           const PolicyNet& net, const RolloutOptions& options, std::uint64_t seed) {
  if (!pipeline.environment) throw Error("gnn policy training needs pipeline.environment");
  const GroundTruth* truth = pipeline.environment->ground_truth();
  if (!truth) throw Error("environment '" + pipeline.environment->dataset_name() + "' has no ground truth to train on");
  RolloutOptions o = options;
  o.graph_step_limit = pipeline.settings.task.step_limit;
  std::unique_ptr<SelectionPolicy> slot = std::make_unique<RolloutPolicy>(net, *truth, o, seed);
  auto* policy = static_cast<RolloutPolicy*>(slot.get());
  // The pipeline's own selection stage goes back in place however the episode ends.
  struct Borrow {
    Pipeline& p;
    std::unique_ptr<SelectionPolicy>& slot;
    Borrow(Pipeline& pp, std::unique_ptr<SelectionPolicy>& s) : p(pp), slot(s) { std::swap(p.selection_policy, slot); }
    ~Borrow() { std::swap(p.selection_policy, slot); }
  } borrow(pipeline, slot);

  NavigatorOptions nav;
  nav.step_limit = std::min(options.step_limit, pipeline.settings.task.step_limit);
  nav.max_flight_time = pipeline.settings.task.max_flight_time;
  nav.max_planning_failures = pipeline.settings.eval.max_planning_failures;
  const ImageRGB goal = pipeline.environment->goal_image(episode, dataset_dir);
  const NavigationOutcome outcome = navigate(pipeline, episode, goal, nav);
  const EpisodeRecord record = judge_episode(episode, outcome, *truth, pipeline.settings.task.success_distance);

  EpisodeRollout r;
  r.episode_id = episode.episode_id;
  r.scene_id = episode.scene_id;
  r.success = record.success;
  r.spl = record.spl;
  r.termination = to_string(record.termination);
  r.expert_decisions = policy->expert_decisions();
  r.samples = std::move(policy->samples());
  const std::vector<double>& d = policy->distances();
  const double final_d = true_distance(*truth, outcome.final_observation.pose.position);
  const RewardSettings& w = options.reward;
  for (size_t k = 0; k < r.samples.size(); ++k) {
    const double before = d[k], after = k + 1 < d.size() ? d[k + 1] : final_d;
    double reward = -w.omega_s;
    if (std::isfinite(before) && std::isfinite(after)) reward += w.omega_d * (before - after);
    if (k + 1 == r.samples.size() && r.success) reward += w.goal_reward;
    r.rewards.push_back(static_cast<float>(reward));
    r.episode_return += reward;
  }
  // The step and flight-time budgets end an episode as Termination::step_limit: a cut-off, after
  // which the return would have gone on; everything else (a stop, a collision, no nodes) ends it.
  r.truncated = record.termination == Termination::step_limit;
  const double bootstrap = r.truncated && !r.samples.empty() ? r.samples.back().value : 0.0;
  fill_advantages(r.samples, r.rewards, options.gamma, options.lambda, bootstrap);
  r.returns.assign(r.rewards.size(), 0.0f);
  double g = 0.0;
  for (int k = static_cast<int>(r.rewards.size()) - 1; k >= 0; --k) r.returns[k] = static_cast<float>(g = r.rewards[k] + options.gamma * g);
  return r;
}

}  // namespace qnav::gnn

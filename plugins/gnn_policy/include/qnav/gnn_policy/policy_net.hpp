#pragma once
// The learned action-node policy's network (paper, "Action Node Selection Policy", Eq. 6-9):
// a graph encoder of L layers, each
//   Eq. 6  graph attention over the observation layer with edge features (EGAT; the edge
//          length enters the attention logits, self loops included),
//   Eq. 7  cross-layer attention from the object nodes linked to each observation node
//          (off in the "w/o Obj-to-Obs Feature Fusion" ablation: NetShape::cross_layer),
//   Eq. 8  MLP_obs over [h', h''] (with a residual connection and layer norm, for stable
//          training from few decisions),
//   Eq. 9  W_c projecting each action node's observation node onto it, added to the node's
//          own embedding (kind, IG or Cov, D, |Δψ|, edge weight; see policy_graph.hpp);
// then a pointer-network decoder whose query is [MLP(x_t), MLP(f_g)], attending over the
// action nodes: π(v_i | o_t) = softmax_i(MLP(tanh(W_h h_i + W_q q))), the MLP of
// decoder_layers linear layers (1: the classic v^T of Vinyals et al.); and a value head (MLP)
// on the shared encoder. With NetShape::score_prior the pointer's logits also get
// exp(s)·prior_i, a learned scale s times the hand-written rule's preference
// (PolicyGraph::prior): a residual on memory_greedy, which the network starts from and learns
// to correct (not in the paper; docs/learned_policy.md). Graphs of any size go in batches (the graphs stacked, edges as index lists). LibTorch stays
// in policy_net.cpp; this header is plain C++.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "qnav/gnn_policy/policy_graph.hpp"

namespace qnav::gnn {

struct NetShape {
  int goal_embedding = 0;   // width of g^obs in f_g (follows the observation encoder)
  int hidden = 128;         // feature width ("128-dimensional hidden features")
  int layers = 2;           // L
  int heads = 4;            // attention heads; hidden must be a multiple
  int decoder_layers = 2;   // layers of the pointer's scoring MLP ("a two-layer MLP")
  bool cross_layer = true;  // Eq. 7; false: the "w/o Obj-to-Obs Feature Fusion" ablation
  bool score_prior = false; // logits += exp(s)·PolicyGraph::prior (a residual on memory_greedy)
};
std::string describe(const NetShape& s);

struct PolicyOutput {
  std::vector<float> probabilities;  // π(v_i | o_t) per action node
  float value = 0.0f;                // V(o_t)
};

// One decision as training data: the graph, the privileged expert's distribution over its
// action nodes (imitation), and what the behaviour policy did (PPO).
struct Sample {
  PolicyGraph graph;
  std::vector<float> expert;   // sums to 1 over graph.actions (empty: no expert label)
  int action = -1;             // the node flown to
  float log_prob = 0.0f;       // log π_old(action)
  float value = 0.0f;          // V_old
  float advantage = 0.0f;      // GAE
  float ret = 0.0f;            // the value target (GAE return)
};

struct Losses {
  double policy = 0.0;    // imitation: soft cross-entropy; PPO: the clipped surrogate (negated)
  double value = 0.0;     // mean squared error to the return
  double entropy = 0.0;   // mean entropy of π
  double clip_fraction = 0.0;  // PPO: share of samples whose ratio was clipped
};

struct PpoOptions {
  double clip = 0.2;
  double value_coefficient = 0.5;
  double entropy_coefficient = 0.01;
  double max_grad_norm = 0.5;
};

class PolicyNet {
 public:
  // Fresh weights from torch's generator seeded with `seed`. Throws qnav::Error on a shape
  // that cannot be built (hidden not a multiple of heads, non-positive sizes).
  PolicyNet(const NetShape& shape, std::uint64_t seed);
  ~PolicyNet();
  PolicyNet(PolicyNet&&) noexcept;
  PolicyNet& operator=(PolicyNet&&) noexcept;

  // Weights plus the recorded shape and feature layout. Throws qnav::Error naming the file
  // when it is missing, not a checkpoint of this policy, made for another feature layout, or
  // its weights disagree with its recorded shape.
  static PolicyNet load(const std::filesystem::path& file);
  void save(const std::filesystem::path& file) const;
  // The element-wise mean of the checkpoints' weights (an average over training iterations, as
  // stochastic weight averaging takes it). Throws qnav::Error naming the file that cannot be
  // loaded or whose shape differs from the first's (both shapes named), or on an empty list.
  static PolicyNet average(const std::vector<std::filesystem::path>& files);
  const NetShape& shape() const;

  // Inference on one graph (no gradients, one thread is enough: see the policy benchmark).
  // Throws qnav::Error when the graph's goal width differs from the shape's.
  PolicyOutput evaluate(const PolicyGraph& graph) const;

  // Parameter names with the norm of their gradient after one imitation loss on `samples`
  // (tests: every layer must learn).
  std::vector<std::pair<std::string, double>> gradient_norms(const std::vector<const Sample*>& samples);

 private:
  friend class PolicyOptimizer;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Adam over a PolicyNet, with the two training steps.
class PolicyOptimizer {
 public:
  PolicyOptimizer(PolicyNet& net, double learning_rate);
  ~PolicyOptimizer();
  // Soft cross-entropy to the expert's distribution + value_coefficient * (V - ret)^2.
  Losses imitation_step(const std::vector<const Sample*>& batch, double value_coefficient);
  // The clipped PPO objective with value loss and entropy bonus (advantages normalised in the batch).
  Losses ppo_step(const std::vector<const Sample*>& batch, const PpoOptions& options);
  // Imitation and value losses without a step (validation).
  Losses imitation_loss(const std::vector<const Sample*>& batch, double value_coefficient) const;
  void set_learning_rate(double lr);
  void save_state(const std::filesystem::path& file) const;
  void load_state(const std::filesystem::path& file);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Sets LibTorch's intra-op threads for the whole process (the policy benchmark's "one core").
void set_torch_threads(int threads);

}  // namespace qnav::gnn

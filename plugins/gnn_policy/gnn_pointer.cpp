// selection_policy "gnn_pointer": the paper's learned decision maker ("Action Node Selection
// Policy"): the memory-graph encoder (Eq. 6-9) and the pointer-network decoder give
// π(v_i | o_t) over the offered action nodes, and the drone flies to the most probable one
// (or one drawn from π). A thin adapter over libqnav_gnn, which `qnav train` trains.
// In argmax mode the node chosen last is kept until it is reached or clearly beaten
// (qnav/navigation/node_commitment.hpp, on π's values): the paper's policy flies each chosen
// node to its end, and with bspline, which re-plans every 1.5 s of flight, a fresh argmax at
// every re-plan swaps between near-equal nodes. `commit: false` is the earlier rule.
#include <algorithm>
#include <functional>
#include <memory>
#include <random>

#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/gnn_policy/checkpoint_path.hpp"
#include "qnav/gnn_policy/policy_graph.hpp"
#include "qnav/gnn_policy/policy_net.hpp"
#include "qnav/navigation/node_commitment.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/selection_policy.hpp"

namespace {

using qnav::gnn::PolicyNet;

struct GnnPointerOptions {
  std::string checkpoint;    // "" = checkpoints/gnn_pointer/ours.pt
  std::string mode = "argmax";
  int seed = 0;              // for mode: sample
};

class GnnPointer final : public qnav::SelectionPolicy {
 public:
  static qnav::ParamList parameters() {
    const GnnPointerOptions d;
    // The commitment applies in mode argmax only; the policy itself knows no shortcut priority.
    return qnav::ParamList{
               qnav::param<std::string>("checkpoint", d.checkpoint,
                                        "checkpoint from 'qnav train' (a path, or a file name in checkpoints/gnn_pointer/; "
                                        "empty: ours.pt, the full method's)"),
               qnav::param<std::string>("mode", d.mode, "argmax: the most probable node; sample: a node drawn from pi")
                   .one_of({"argmax", "sample"}),
               qnav::param<int>("seed", d.seed, "mode sample: seed, mixed with each episode's start pose").range(0, 1 << 30),
           } +
           qnav::NodeCommitment::parameters(true);
  }

  GnnPointer(const qnav::Params& p, const qnav::PluginContext& ctx)
      : key_(ctx.key_path), sample_(p.get<std::string>("mode") == "sample"), seed_(p.get_int("seed")),
        step_limit_(ctx.settings->task.step_limit),
        commitment_(qnav::NodeCommitment::options(p, false)) {
    try {
      checkpoint_ = qnav::gnn::resolve_checkpoint(p.get<std::string>("checkpoint")).string();
      net_ = std::make_unique<PolicyNet>(PolicyNet::load(checkpoint_));
    } catch (const qnav::Error& e) {
      throw qnav::ConfigError(key_ + ".checkpoint: " + e.what());
    }
  }

  int select(const qnav::SelectionInput& in) override {
    if (!in.nodes || in.nodes->empty()) return -1;
    qnav::gnn::GraphOptions go;
    go.step_limit = step_limit_;
    go.goal_embedding = net_->shape().goal_embedding;
    go.score_prior = net_->shape().score_prior;
    qnav::gnn::PolicyGraph graph;
    try {
      graph = qnav::gnn::build_policy_graph(in, go);
    } catch (const qnav::Error& e) {
      // Every decision would fail the same way: the checkpoint does not fit the encoders.
      throw qnav::ConfigError(key_ + ".checkpoint: " + checkpoint_ + ": " + e.what());
    }
    const auto out = net_->evaluate(graph);
    const auto& p = out.probabilities;
    if (!sample_) {
      const int best = static_cast<int>(std::max_element(p.begin(), p.end()) - p.begin());
      const std::vector<double> value(p.begin(), p.end());
      const auto [lo, hi] = std::minmax_element(value.begin(), value.end());
      return commitment_.choose(in, value, std::max(*hi - *lo, 1e-9), best);
    }
    // One generator per episode, seeded by the start pose, so sampled runs repeat whatever
    // order worker processes take the episodes in.
    if (in.step == 0 && last_step_ != 0) {
      const auto h = std::hash<double>{}(in.pose.position.x() * 1e3 + in.pose.position.y() * 1e6 + in.pose.yaw());
      rng_.seed(static_cast<std::uint64_t>(seed_) * 0x9e3779b97f4a7c15ull ^ h);
    }
    last_step_ = in.step;
    std::discrete_distribution<int> pick(p.begin(), p.end());
    return pick(rng_);
  }
  void reset() override {
    last_step_ = -1;
    commitment_.reset();
  }

 private:
  std::string key_, checkpoint_;
  bool sample_;
  int seed_, step_limit_;
  int last_step_ = -1;
  std::mt19937_64 rng_;
  std::unique_ptr<PolicyNet> net_;
  qnav::NodeCommitment commitment_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::SelectionPolicy, GnnPointer, "gnn_pointer",
                     "the learned policy: memory-graph encoder + pointer network over the action nodes (qnav train)")

// selection_policy "memory_greedy": greedy_score with the memory graph's semantic cue — the
// heuristic stand-in for the learned policy until it exists. Each action node's score S(V_i)
// (Eq. 3 / 4) gains a bonus when its observation node (ActionNode::observation_node, linked
// by safe A* length) sees object nodes like the goal object: the hand-written counterpart of
// the encoder's cross-layer passing (Eq. 7-9), which lets objects pull the drone towards the
// action nodes near them. The bonus is scaled by the spread of the offered scores, so it means
// the same whatever the scale of IG (voxel counts) at this decision.
//
// Commitment: with a planner that flies a prefix of the way per decision (bspline re-plans
// every 1.5 s), greedy selection is asked again long before the node is reached; the frontier
// changes a little with each leg, the best of two near-equal nodes on opposite sides flips, and
// the drone dithers between them (stop 24's test run: 7 of 30 episodes spent the whole 400 s
// flight budget in one or two rooms). The node chosen last is therefore kept while a node of
// the same kind (and, for a shortcut, the same object) is still offered near its position and
// not yet reached, unless another node's value beats it by `switch_margin` score spreads or a
// shortcut node appears (prefer_shortcut). FUEL keeps its tour's first viewpoint the same way.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "qnav/memory/memory_graph.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/selection_policy.hpp"

namespace {

class MemoryGreedy final : public qnav::SelectionPolicy {
 public:
  static qnav::ParamList parameters() {
    using qnav::param;
    return {
        param<bool>("prefer_shortcut", true, "a shortcut node beats any exploration node"),
        param<double>("semantic_weight", 0.5,
                      "bonus for a node whose observation node sees an object like the goal, in units of the score spread")
            .range(0.0, 100),
        param<double>("observation_weight", 0.0,
                      "bonus for the node's observation node's similarity to the goal image (r^obs vs g^obs)")
            .range(0.0, 100),
        param<double>("min_similarity", 0.3, "object nodes less similar to the goal object than this give no bonus")
            .range(-1.0, 0.99),
        param<bool>("commit", true, "keep flying to the node chosen last while it is offered and not reached"),
        param<double>("commit_radius", 1.0,
                      "an offered node of the same kind this near the last choice's viewpoint continues it, m")
            .range(0.0, 100),
        param<double>("reached_distance", 0.5, "the last choice is reached within this distance, m").range(0.0, 100),
        param<double>("switch_margin", 0.5,
                      "another node replaces the kept one when its value is higher by this many score spreads")
            .range(0.0, 100),
        param<int>("max_commit_decisions", 20, "decisions after which a kept node is chosen afresh").range(1, 100000),
    };
  }
  MemoryGreedy(const qnav::Params& p, const qnav::PluginContext&)
      : prefer_shortcut_(p.get<bool>("prefer_shortcut")),
        semantic_weight_(p.get_double("semantic_weight")),
        observation_weight_(p.get_double("observation_weight")),
        min_similarity_(p.get_double("min_similarity")),
        commit_(p.get<bool>("commit")),
        commit_radius_(p.get_double("commit_radius")),
        reached_distance_(p.get_double("reached_distance")),
        switch_margin_(p.get_double("switch_margin")),
        max_commit_decisions_(p.get_int("max_commit_decisions")) {}

  void reset() override {
    have_last_ = false;
    committed_for_ = 0;
  }

  int select(const qnav::SelectionInput& in) override {
    const auto& nodes = *in.nodes;
    if (nodes.empty()) return -1;
    double lo = nodes[0].viewpoint.score, hi = lo;
    for (const auto& n : nodes) lo = std::min(lo, n.viewpoint.score), hi = std::max(hi, n.viewpoint.score);
    const double spread = std::max(hi - lo, 1e-9);
    std::vector<double> value(nodes.size());
    int best = -1;
    for (int i = 0; i < static_cast<int>(nodes.size()); ++i) {
      value[i] = nodes[i].viewpoint.score + spread * bonus(nodes[i], in.memory);
      if (best < 0 || better(nodes[i], value[i], nodes[best], value[best])) best = i;
    }
    const int kept = commit_ ? continued(in, value, spread, best) : -1;
    const int chosen = kept >= 0 ? kept : best;
    committed_for_ = kept >= 0 ? committed_for_ + 1 : 0;
    if (debug_) {
      const auto& n = nodes[chosen];
      std::fprintf(stderr, "memory_greedy step %d at (%.2f %.2f %.2f): %s %s %d (cluster %d) at (%.2f %.2f %.2f) score %.2f value %.2f of %zu, D %.2f\n",
                   in.step, in.pose.position.x(), in.pose.position.y(), in.pose.position.z(), kept >= 0 ? "kept" : "chosen",
                   n.kind == qnav::ActionNode::Kind::shortcut ? "shortcut" : "exploration", chosen, n.cluster,
                   n.viewpoint.position.x(), n.viewpoint.position.y(), n.viewpoint.position.z(), n.viewpoint.score,
                   value[chosen], nodes.size(), n.path_length);
    }
    have_last_ = true;
    last_ = nodes[chosen];
    return chosen;
  }

 private:
  // In [0, semantic_weight + observation_weight].
  double bonus(const qnav::ActionNode& n, const qnav::MemoryGraph* memory) const {
    if (!memory || n.observation_node < 0 || n.observation_node >= static_cast<int>(memory->observations().size()))
      return 0.0;
    double semantic = 0.0;
    for (int id : memory->objects_seen_from(n.observation_node)) {
      const double s = memory->goal_similarity(memory->objects()[id]);
      semantic = std::max(semantic, (s - min_similarity_) / (1.0 - min_similarity_));
    }
    const double obs = std::max(0.0, memory->observations()[n.observation_node].goal_similarity);
    return semantic_weight_ * semantic + observation_weight_ * obs;
  }
  // The offered node that continues the last choice, or -1 when the choice is free.
  int continued(const qnav::SelectionInput& in, const std::vector<double>& value, double spread, int best) const {
    if (!have_last_ || committed_for_ >= max_commit_decisions_) return -1;
    if ((in.pose.position - last_.viewpoint.position).norm() <= reached_distance_) return -1;
    const auto& nodes = *in.nodes;
    int kept = -1;
    double nearest = commit_radius_;
    for (int i = 0; i < static_cast<int>(nodes.size()); ++i) {
      const auto& n = nodes[i];
      if (n.kind != last_.kind) continue;
      if (n.kind == qnav::ActionNode::Kind::shortcut && n.cluster != last_.cluster) continue;
      const double d = (n.viewpoint.position - last_.viewpoint.position).norm();
      if (d <= nearest) kept = i, nearest = d;
    }
    if (kept < 0 || kept == best) return kept;
    if (prefer_shortcut_ && nodes[best].kind != nodes[kept].kind) return -1;  // a shortcut appeared
    return value[best] > value[kept] + switch_margin_ * spread ? -1 : kept;
  }
  bool better(const qnav::ActionNode& a, double va, const qnav::ActionNode& b, double vb) const {
    if (prefer_shortcut_ && a.kind != b.kind) return a.kind == qnav::ActionNode::Kind::shortcut;
    return va > vb;
  }
  bool prefer_shortcut_;
  double semantic_weight_, observation_weight_, min_similarity_;
  bool commit_;
  double commit_radius_, reached_distance_, switch_margin_;
  int max_commit_decisions_;
  bool debug_ = std::getenv("QNAV_DEBUG_SELECT") != nullptr;  // one line per decision on stderr
  bool have_last_ = false;
  qnav::ActionNode last_;  // the node chosen at the last decision
  int committed_for_ = 0;  // decisions in a row the last choice was kept
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::SelectionPolicy, MemoryGreedy, "memory_greedy",
                     "the highest score plus a bonus for nodes whose observation node sees objects like the goal")

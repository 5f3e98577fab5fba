// selection_policy "memory_greedy": greedy_score with the memory graph's semantic cue — the
// heuristic stand-in for the learned policy until it exists. Each action node's score S(V_i)
// (Eq. 3 / 4) gains a bonus when its observation node (ActionNode::observation_node, linked
// by safe A* length) sees object nodes like the goal object: the hand-written counterpart of
// the encoder's cross-layer passing (Eq. 7-9), which lets objects pull the drone towards the
// action nodes near them. The bonus is scaled by the spread of the offered scores, so it means
// the same whatever the scale of IG (voxel counts) at this decision. The node chosen last is
// kept until it is reached or clearly beaten (qnav/navigation/node_commitment.hpp): without
// that, stop 24's test run spent the whole 400 s flight budget dithering in 7 of 30 episodes.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "qnav/memory/memory_graph.hpp"
#include "qnav/navigation/node_commitment.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/selection_policy.hpp"

namespace {

class MemoryGreedy final : public qnav::SelectionPolicy {
 public:
  static qnav::ParamList parameters() {
    using qnav::param;
    return qnav::ParamList{
               param<bool>("prefer_shortcut", true, "a shortcut node beats any exploration node"),
               param<double>("semantic_weight", 0.5,
                             "bonus for a node whose observation node sees an object like the goal, in units of the score spread")
                   .range(0.0, 100),
               param<double>("observation_weight", 0.0,
                             "bonus for the node's observation node's similarity to the goal image (r^obs vs g^obs)")
                   .range(0.0, 100),
               param<double>("min_similarity", 0.3, "object nodes less similar to the goal object than this give no bonus")
                   .range(-1.0, 0.99),
           } +
           qnav::NodeCommitment::parameters(true);
  }
  MemoryGreedy(const qnav::Params& p, const qnav::PluginContext&)
      : prefer_shortcut_(p.get<bool>("prefer_shortcut")),
        semantic_weight_(p.get_double("semantic_weight")),
        observation_weight_(p.get_double("observation_weight")),
        min_similarity_(p.get_double("min_similarity")),
        commitment_(qnav::NodeCommitment::options(p, prefer_shortcut_)) {}

  void reset() override { commitment_.reset(); }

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
    const int chosen = commitment_.choose(in, value, spread, best);
    if (debug_) {
      const auto& n = nodes[chosen];
      std::fprintf(stderr, "memory_greedy step %d at (%.2f %.2f %.2f): %s %s %d (cluster %d) at (%.2f %.2f %.2f) score %.2f value %.2f of %zu, D %.2f\n",
                   in.step, in.pose.position.x(), in.pose.position.y(), in.pose.position.z(),
                   commitment_.kept() ? "kept" : "chosen", n.kind == qnav::ActionNode::Kind::shortcut ? "shortcut" : "exploration",
                   chosen, n.cluster, n.viewpoint.position.x(), n.viewpoint.position.y(), n.viewpoint.position.z(),
                   n.viewpoint.score, value[chosen], nodes.size(), n.path_length);
    }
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
  bool better(const qnav::ActionNode& a, double va, const qnav::ActionNode& b, double vb) const {
    if (prefer_shortcut_ && a.kind != b.kind) return a.kind == qnav::ActionNode::Kind::shortcut;
    return va > vb;
  }
  bool prefer_shortcut_;
  double semantic_weight_, observation_weight_, min_similarity_;
  qnav::NodeCommitment commitment_;
  bool debug_ = std::getenv("QNAV_DEBUG_SELECT") != nullptr;  // one line per decision on stderr
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::SelectionPolicy, MemoryGreedy, "memory_greedy",
                     "the highest score plus a bonus for nodes whose observation node sees objects like the goal")

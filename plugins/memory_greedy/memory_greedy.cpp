// selection_policy "memory_greedy": greedy_score with the memory graph's semantic cue, the
// hand-written counterpart of the learned policy. Each action node's score S(V_i) (Eq. 3 / 4)
// gains a bonus when its observation node (ActionNode::observation_node, linked by safe A*
// length) sees object nodes like the goal object (qnav/navigation/semantic_value.hpp, which the
// learned policy's score prior reads too). The node chosen last is
// kept until it is reached or clearly beaten (qnav/navigation/node_commitment.hpp): without
// that, stop 24's test run spent the whole 400 s flight budget dithering in 7 of 30 episodes.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "qnav/navigation/node_commitment.hpp"
#include "qnav/navigation/semantic_value.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/selection_policy.hpp"

namespace {

class MemoryGreedy final : public qnav::SelectionPolicy {
 public:
  static qnav::ParamList parameters() {
    using qnav::param;
    const qnav::SemanticValueOptions d;
    return qnav::ParamList{
               param<bool>("prefer_shortcut", true, "a shortcut node beats any exploration node"),
               param<double>("semantic_weight", d.semantic_weight,
                             "bonus for a node whose observation node sees an object like the goal, in units of the score spread")
                   .range(0.0, 100),
               param<double>("observation_weight", d.observation_weight,
                             "bonus for the node's observation node's similarity to the goal image (r^obs vs g^obs)")
                   .range(0.0, 100),
               param<double>("min_similarity", d.min_similarity, "object nodes less similar to the goal object than this give no bonus")
                   .range(-1.0, 0.99),
           } +
           qnav::NodeCommitment::parameters(true);
  }
  MemoryGreedy(const qnav::Params& p, const qnav::PluginContext&)
      : prefer_shortcut_(p.get<bool>("prefer_shortcut")), commitment_(qnav::NodeCommitment::options(p, prefer_shortcut_)) {
    value_options_.semantic_weight = p.get_double("semantic_weight");
    value_options_.observation_weight = p.get_double("observation_weight");
    value_options_.min_similarity = p.get_double("min_similarity");
  }

  void reset() override { commitment_.reset(); }

  int select(const qnav::SelectionInput& in) override {
    const auto& nodes = *in.nodes;
    if (nodes.empty()) return -1;
    const qnav::SemanticValues sv = qnav::semantic_values(nodes, in.memory, value_options_);
    const std::vector<double>& value = sv.value;
    const double spread = sv.spread;
    int best = -1;
    for (int i = 0; i < static_cast<int>(nodes.size()); ++i)
      if (best < 0 || better(nodes[i], value[i], nodes[best], value[best])) best = i;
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
  bool better(const qnav::ActionNode& a, double va, const qnav::ActionNode& b, double vb) const {
    if (prefer_shortcut_ && a.kind != b.kind) return a.kind == qnav::ActionNode::Kind::shortcut;
    return va > vb;
  }
  bool prefer_shortcut_;
  qnav::SemanticValueOptions value_options_;
  qnav::NodeCommitment commitment_;
  bool debug_ = std::getenv("QNAV_DEBUG_SELECT") != nullptr;  // one line per decision on stderr
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::SelectionPolicy, MemoryGreedy, "memory_greedy",
                     "the highest score plus a bonus for nodes whose observation node sees objects like the goal")

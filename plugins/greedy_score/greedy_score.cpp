// selection_policy "greedy_score": the action node with the highest score S(V_i) (Eq. 3 / 4).
// The heuristic stand-in for the learned pointer-network policy, so exploration can be
// evaluated on its own. With `commit: true` the node chosen last is kept until it is reached
// or clearly beaten (qnav/navigation/node_commitment.hpp). Off by default: on the exploration
// benchmark it changed AUC by -0.007 (astar_follower) and -0.008 (bspline), within the noise.
#include <algorithm>
#include <vector>

#include "qnav/navigation/node_commitment.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/selection_policy.hpp"

namespace {

class GreedyScore final : public qnav::SelectionPolicy {
 public:
  static qnav::ParamList parameters() {
    return qnav::ParamList{qnav::param<bool>("prefer_shortcut", true, "a shortcut node beats any exploration node")} +
           qnav::NodeCommitment::parameters(false);
  }
  GreedyScore(const qnav::Params& p, const qnav::PluginContext&)
      : prefer_shortcut_(p.get<bool>("prefer_shortcut")),
        commitment_(qnav::NodeCommitment::options(p, prefer_shortcut_)) {}
  void reset() override { commitment_.reset(); }
  int select(const qnav::SelectionInput& in) override {
    const auto& nodes = *in.nodes;
    if (nodes.empty()) return -1;
    std::vector<double> value(nodes.size());
    int best = -1;
    for (int i = 0; i < static_cast<int>(nodes.size()); ++i) {
      value[i] = nodes[i].viewpoint.score;
      if (best < 0 || better(nodes[i], nodes[best])) best = i;
    }
    const auto [lo, hi] = std::minmax_element(value.begin(), value.end());
    return commitment_.choose(in, value, std::max(*hi - *lo, 1e-9), best);
  }

 private:
  bool better(const qnav::ActionNode& a, const qnav::ActionNode& b) const {
    if (prefer_shortcut_ && a.kind != b.kind) return a.kind == qnav::ActionNode::Kind::shortcut;
    return a.viewpoint.score > b.viewpoint.score;
  }
  bool prefer_shortcut_;
  qnav::NodeCommitment commitment_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::SelectionPolicy, GreedyScore, "greedy_score", "the action node with the highest score")

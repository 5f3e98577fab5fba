// selection_policy "greedy_score": the action node with the highest score S(V_i) (Eq. 3 / 4).
// The heuristic stand-in for the learned pointer-network policy, so exploration can be
// evaluated on its own.
#include "qnav/plugin/register.hpp"
#include "qnav/stages/selection_policy.hpp"

namespace {

class GreedyScore final : public qnav::SelectionPolicy {
 public:
  static qnav::ParamList parameters() {
    return {qnav::param<bool>("prefer_shortcut", true, "a shortcut node beats any exploration node")};
  }
  GreedyScore(const qnav::Params& p, const qnav::PluginContext&) : prefer_shortcut_(p.get<bool>("prefer_shortcut")) {}
  int select(const qnav::SelectionInput& in) override {
    int best = -1;
    for (int i = 0; i < static_cast<int>(in.nodes->size()); ++i) {
      if (best < 0 || better((*in.nodes)[i], (*in.nodes)[best])) best = i;
    }
    return best;
  }

 private:
  bool better(const qnav::ActionNode& a, const qnav::ActionNode& b) const {
    if (prefer_shortcut_ && a.kind != b.kind) return a.kind == qnav::ActionNode::Kind::shortcut;
    return a.viewpoint.score > b.viewpoint.score;
  }
  bool prefer_shortcut_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::SelectionPolicy, GreedyScore, "greedy_score", "the action node with the highest score")

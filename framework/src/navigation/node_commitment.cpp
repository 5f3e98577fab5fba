#include "qnav/navigation/node_commitment.hpp"

namespace qnav {

ParamList NodeCommitment::parameters(bool commit_default) {
  return {
      param<bool>("commit", commit_default, "keep flying to the node chosen last while it is offered and not reached"),
      param<double>("commit_radius", 1.0, "an offered node of the same kind this near the last choice's viewpoint continues it, m")
          .range(0.0, 100),
      param<double>("reached_distance", 0.5, "the last choice is reached within this distance, m").range(0.0, 100),
      param<double>("switch_margin", 0.5, "another node replaces the kept one when its value is higher by this many score spreads")
          .range(0.0, 100),
      param<int>("max_commit_decisions", 20, "decisions after which a kept node is chosen afresh").range(1, 100000),
  };
}

CommitmentOptions NodeCommitment::options(const Params& p, bool prefer_shortcut) {
  CommitmentOptions o;
  o.enabled = p.get<bool>("commit");
  o.radius = p.get_double("commit_radius");
  o.reached_distance = p.get_double("reached_distance");
  o.switch_margin = p.get_double("switch_margin");
  o.max_decisions = p.get_int("max_commit_decisions");
  o.prefer_shortcut = prefer_shortcut;
  return o;
}

void NodeCommitment::reset() {
  have_last_ = false;
  committed_for_ = 0;
}

int NodeCommitment::choose(const SelectionInput& in, const std::vector<double>& value, double spread, int best) {
  if (best < 0) return best;
  const int kept = options_.enabled ? continued(in, value, spread, best) : -1;
  const int chosen = kept >= 0 ? kept : best;
  committed_for_ = kept >= 0 ? committed_for_ + 1 : 0;
  have_last_ = true;
  last_ = (*in.nodes)[chosen];
  return chosen;
}

int NodeCommitment::continued(const SelectionInput& in, const std::vector<double>& value, double spread, int best) const {
  if (!have_last_ || committed_for_ >= options_.max_decisions) return -1;
  if ((in.pose.position - last_.viewpoint.position).norm() <= options_.reached_distance) return -1;
  const std::vector<ActionNode>& nodes = *in.nodes;
  int kept = -1;
  double nearest = options_.radius;
  for (int i = 0; i < static_cast<int>(nodes.size()); ++i) {
    const ActionNode& n = nodes[i];
    if (n.kind != last_.kind) continue;
    if (n.kind == ActionNode::Kind::shortcut && n.cluster != last_.cluster) continue;
    const double d = (n.viewpoint.position - last_.viewpoint.position).norm();
    if (d <= nearest) kept = i, nearest = d;
  }
  if (kept < 0 || kept == best) return kept;
  if (options_.prefer_shortcut && nodes[best].kind != nodes[kept].kind) return -1;  // a shortcut appeared
  return value[best] > value[kept] + options_.switch_margin * spread ? -1 : kept;
}

}  // namespace qnav

#pragma once
// Commitment to the action node chosen last, for selection policies that pick one node per
// decision by a value (greedy_score, memory_greedy). With a planner that flies a prefix of the
// way per decision (bspline re-plans every 1.5 s of flight, each re-plan a decision) a greedy
// rule is asked again long before its node is reached; the frontier changes a little with every
// leg, the better of two near-equal nodes on opposite sides of a room flips, and the drone
// dithers between them. The node chosen last is kept while a node of the same kind (for a
// shortcut, of the same object) is still offered near its viewpoint and not yet reached, unless
// another node's value beats it by a margin, a shortcut node appears (prefer_shortcut), or it
// was kept for too many decisions. FUEL keeps its tour's first viewpoint the same way
// (fuel_tour's `commit`). Not in the paper, whose policy flies each node to its end.
#include <vector>

#include "qnav/config/params.hpp"
#include "qnav/stages/selection_policy.hpp"

namespace qnav {

struct CommitmentOptions {
  bool enabled = true;
  double radius = 1.0;            // an offered node this near the last choice's viewpoint continues it, m
  double reached_distance = 0.5;  // the last choice is reached within this distance, m
  double switch_margin = 0.5;     // another node wins when its value is higher by this many score spreads
  int max_decisions = 20;         // decisions after which a kept node is chosen afresh
  bool prefer_shortcut = true;    // a shortcut node always replaces a kept exploration node
};

class NodeCommitment {
 public:
  // The parameters `commit` (default `commit_default`), `commit_radius`, `reached_distance`,
  // `switch_margin` and `max_commit_decisions`, for a policy's parameters().
  static ParamList parameters(bool commit_default);
  static CommitmentOptions options(const Params& p, bool prefer_shortcut);

  explicit NodeCommitment(const CommitmentOptions& options) : options_(options) {}
  void reset();
  // `value[i]` is the policy's value of node i, `spread` the spread of the offered scores (the
  // margin's unit), `best` the policy's own choice. Returns the node to fly to (`best` or the
  // node that continues the last choice) and remembers it.
  int choose(const SelectionInput& in, const std::vector<double>& value, double spread, int best);
  // Whether the last choose() kept the earlier choice.
  bool kept() const { return committed_for_ > 0; }

 private:
  int continued(const SelectionInput& in, const std::vector<double>& value, double spread, int best) const;
  CommitmentOptions options_;
  bool have_last_ = false;
  ActionNode last_;        // the node chosen at the last decision
  int committed_for_ = 0;  // decisions in a row the last choice was kept
};

}  // namespace qnav

#pragma once
// The hand-written semantic value of each offered action node, memory_greedy's rule: the
// node's score S(V_i) (Eq. 3 / Eq. 4) plus a bonus when its observation node
// (ActionNode::observation_node) sees object nodes like the goal object, the bonus in units of
// the offered scores' spread so that it means the same whatever the scale of IG at this
// decision. It is the heuristic counterpart of the encoder's cross-layer passing (paper,
// "Action Node Selection Policy", Eq. 7-9): objects pull the drone towards the action nodes
// near them. Shared by the memory_greedy selection policy and by the learned policy's score
// prior (qnav/gnn_policy/policy_graph.hpp), so both read one definition.
#include <vector>

#include "qnav/stages/selection_policy.hpp"

namespace qnav {

struct SemanticValueOptions {
  double semantic_weight = 0.5;     // bonus for an object like the goal, in units of the score spread
  double observation_weight = 0.0;  // bonus for the observation node's similarity to I_g (r^obs vs g^obs)
  double min_similarity = 0.3;      // object nodes less similar to the goal object give no bonus
};

// In [0, semantic_weight + observation_weight]; 0 without a memory graph or an observation link.
double semantic_bonus(const ActionNode& node, const MemoryGraph* memory, const SemanticValueOptions& options);

struct SemanticValues {
  std::vector<double> value;  // S(V_i) + spread * bonus_i, per offered node
  double spread = 1e-9;       // max S - min S over the offered nodes (at least 1e-9)
};
SemanticValues semantic_values(const std::vector<ActionNode>& nodes, const MemoryGraph* memory,
                               const SemanticValueOptions& options);

}  // namespace qnav

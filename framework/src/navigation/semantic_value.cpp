#include "qnav/navigation/semantic_value.hpp"

#include <algorithm>

#include "qnav/memory/memory_graph.hpp"

namespace qnav {

double semantic_bonus(const ActionNode& n, const MemoryGraph* memory, const SemanticValueOptions& o) {
  if (!memory || n.observation_node < 0 || n.observation_node >= static_cast<int>(memory->observations().size()))
    return 0.0;
  double semantic = 0.0;
  for (int id : memory->objects_seen_from(n.observation_node)) {
    const double s = memory->goal_similarity(memory->objects()[id]);
    semantic = std::max(semantic, (s - o.min_similarity) / (1.0 - o.min_similarity));
  }
  const double obs = std::max(0.0, memory->observations()[n.observation_node].goal_similarity);
  return o.semantic_weight * semantic + o.observation_weight * obs;
}

SemanticValues semantic_values(const std::vector<ActionNode>& nodes, const MemoryGraph* memory,
                               const SemanticValueOptions& o) {
  SemanticValues out;
  if (nodes.empty()) return out;
  double lo = nodes[0].viewpoint.score, hi = lo;
  for (const auto& n : nodes) lo = std::min(lo, n.viewpoint.score), hi = std::max(hi, n.viewpoint.score);
  out.spread = std::max(hi - lo, 1e-9);
  out.value.reserve(nodes.size());
  for (const auto& n : nodes) out.value.push_back(n.viewpoint.score + out.spread * semantic_bonus(n, memory, o));
  return out;
}

}  // namespace qnav

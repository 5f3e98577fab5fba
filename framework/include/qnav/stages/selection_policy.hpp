#pragma once
#include <vector>

#include "qnav/plugin/plugin.hpp"
#include "qnav/types/action_node.hpp"
#include "qnav/types/pose.hpp"

namespace qnav {

class MemoryGraph;

struct SelectionInput {
  const std::vector<ActionNode>* nodes = nullptr;
  Pose pose;
  int step = 0;
  // The environment memory graph the nodes link into (null when the pipeline builds none).
  // Read during the call only.
  const MemoryGraph* memory = nullptr;
};

// Picks one action node per decision (paper: graph encoder + pointer network, PPO).
class SelectionPolicy : public Plugin {
 public:
  static constexpr const char* kStageName = "selection_policy";
  ~SelectionPolicy() override;
  virtual void reset() {}
  // Index into *input.nodes; -1 when there is nothing worth selecting.
  virtual int select(const SelectionInput& input) = 0;
};

}  // namespace qnav

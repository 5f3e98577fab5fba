#pragma once
#include <Eigen/Core>
#include <vector>

#include "qnav/plugin/plugin.hpp"
#include "qnav/types/action_node.hpp"
#include "qnav/types/pose.hpp"

namespace qnav {

class MemoryGraph;
class OccupancyMap;

struct SelectionInput {
  const std::vector<ActionNode>* nodes = nullptr;
  Pose pose;
  int step = 0;
  // The environment memory graph the nodes link into (null when the pipeline builds none).
  // Read during the call only.
  const MemoryGraph* memory = nullptr;
  // The online occupancy map (null when the pipeline has none): policies that plan over the
  // nodes (a tour) measure paths between them on it. Read during the call only.
  const OccupancyMap* map = nullptr;
  // The drone's velocity at the decision (the state the planner starts from), m/s.
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
};

// Picks one action node per decision (paper: graph encoder + pointer network, PPO).
class SelectionPolicy : public Plugin {
 public:
  static constexpr const char* kStageName = "selection_policy";
  ~SelectionPolicy() override;
  virtual void reset() {}
  // Index into *input.nodes; -1 when there is nothing worth selecting.
  virtual int select(const SelectionInput& input) = 0;
  // The viewpoints the last select() plans to visit, in order, the selected one first (empty
  // for a policy that plans no further than one node). Drawn on the map pictures.
  virtual std::vector<Viewpoint> planned_tour() const { return {}; }
};

}  // namespace qnav

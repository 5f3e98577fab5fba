#pragma once
#include <Eigen/Geometry>
#include <vector>

#include "qnav/plugin/plugin.hpp"
#include "qnav/types/action_node.hpp"
#include "qnav/types/image.hpp"
#include "qnav/types/observation.hpp"

namespace qnav {

class OccupancyMap;
class MemoryGraph;

// An object that may be the goal instance (from the object layer of the memory graph once
// feature matching fires): the input of object-inspection viewpoints (Eq. 4).
struct SuspectedObject {
  Eigen::AlignedBox3d box;  // world frame
  double similarity = 0.0;  // to the goal (r^obj_t vs r^obj_g); higher is more likely
  int object_node = -1;     // object layer node (-1: none)
};

// What a node generator sees at one decision.
struct NodeGenerationInput {
  const OccupancyMap* map = nullptr;        // null if the pipeline has no map
  const Observation* observation = nullptr; // the latest observation (pose inside)
  const ImageRGB* goal_image = nullptr;     // I_g
  int step = 0;                             // decision index in the episode
  const std::vector<SuspectedObject>* objects = nullptr;  // suspected goal objects (may be null)
  // The environment memory graph (null when the pipeline has no detector and no observation
  // encoder). Generators connect their nodes to its observation nodes (ActionNode::
  // observation_node is an ObservationNode::id). Read during the call only.
  const MemoryGraph* memory = nullptr;
};

// Produces action nodes: exploration viewpoints around frontier clusters (Eq. 3) or
// inspection viewpoints around a matched object (Eq. 4).
class NodeGenerator : public Plugin {
 public:
  static constexpr const char* kStageName = "node_generator";
  ~NodeGenerator() override;
  virtual void reset() {}
  virtual std::vector<ActionNode> generate(const NodeGenerationInput& input) = 0;
};

}  // namespace qnav

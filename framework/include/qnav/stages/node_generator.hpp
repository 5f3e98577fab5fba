#pragma once
#include <vector>

#include "qnav/plugin/plugin.hpp"
#include "qnav/types/action_node.hpp"
#include "qnav/types/image.hpp"
#include "qnav/types/observation.hpp"

namespace qnav {

class OccupancyMap;

// What a node generator sees at one decision.
struct NodeGenerationInput {
  const OccupancyMap* map = nullptr;        // null if the pipeline has no map
  const Observation* observation = nullptr; // the latest observation (pose inside)
  const ImageRGB* goal_image = nullptr;     // I_g
  int step = 0;                             // decision index in the episode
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

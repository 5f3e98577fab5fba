#pragma once
#include <string>

#include "qnav/plugin/plugin.hpp"
#include "qnav/types/image.hpp"
#include "qnav/types/observation.hpp"

namespace qnav {

class MemoryGraph;
struct FramePerception;

struct StopDecision {
  bool stop = false;
  double confidence = 0.0;  // the criterion's own score, for logs
  std::string reason;
};

// What a stop criterion sees after a decision. Read during the call only.
struct StopInput {
  const Observation* observation = nullptr;     // the latest observation; never null
  const MemoryGraph* memory = nullptr;          // null when the pipeline builds no memory graph
  const FramePerception* perception = nullptr;  // this frame's detections and object nodes (null: none)
  int step = 0;                                 // decision index
};

// The object node a criterion would stop at if the search ended now: when the generators have
// no action node left (the space is explored, every suspect inspected), the loop flies to an
// inspection viewpoint of it and stops there. Ending without a stop cannot succeed, a stop at
// the most goal-like object may. Not in the paper, whose episodes end on the step limit.
// A criterion may name an observation node instead (a view like I_g's, when I_g showed no goal
// object): the loop flies to its pose and stops there.
struct LastResort {
  int object_node = -1;       // -1: none
  int observation_node = -1;  // used when object_node is -1; both -1: the episode ends with no action nodes left
  std::string reason;         // why this node, for the episode record
  bool any() const { return object_node >= 0 || observation_node >= 0; }
};

// Decides when the goal instance is in view and the agent should stop
// (paper: a Siamese classifier following Modular ImageNav).
class StopCriterion : public Plugin {
 public:
  static constexpr const char* kStageName = "stop_criterion";
  ~StopCriterion() override;
  // Called once per episode with the goal image I_g.
  virtual void reset(const ImageRGB& goal_image) = 0;
  // Called after every decision with the latest observation.
  virtual StopDecision decide(const StopInput& input) = 0;
  // Asked once per episode, when no action node is left; reads `input.memory`. Default: none.
  virtual LastResort last_resort(const StopInput& /*input*/) { return {}; }
  // For callers with an observation only (tools, tests): no memory, step 0.
  StopDecision decide(const Observation& observation) {
    StopInput in;
    in.observation = &observation;
    return decide(in);
  }
};

}  // namespace qnav

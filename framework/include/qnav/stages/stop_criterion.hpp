#pragma once
#include <string>

#include "qnav/plugin/plugin.hpp"
#include "qnav/types/image.hpp"
#include "qnav/types/observation.hpp"

namespace qnav {

struct StopDecision {
  bool stop = false;
  double confidence = 0.0;  // the criterion's own score, for logs
  std::string reason;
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
  virtual StopDecision decide(const Observation& observation) = 0;
};

}  // namespace qnav

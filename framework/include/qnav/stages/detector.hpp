#pragma once
#include <cstdint>
#include <vector>

#include "qnav/plugin/plugin.hpp"
#include "qnav/types/detection.hpp"
#include "qnav/types/image.hpp"
#include "qnav/types/pose.hpp"

namespace qnav {

// What a detector is given for one image. The goal image I_g goes through the same detector
// as every frame (paper Eq. 1: r^obj_g and c^obj_g come from the same detector and encoders);
// it has no depth and no pose.
struct DetectorInput {
  const ImageRGB* rgb = nullptr;      // never null
  const DepthImage* depth = nullptr;  // null for the goal image
  const Pose* pose = nullptr;         // the camera pose the frame was taken at; null for the goal image
  bool goal_image = false;            // true: this is I_g
};

// 2D object detection feeding the object layer of the memory graph (paper: YOLOE).
// Inputs are read during the call only. Detections come in any order; scores in [0, 1].
class Detector : public Plugin {
 public:
  static constexpr const char* kStageName = "detector";
  ~Detector() override;
  // Called once per episode, before the goal image is detected. A stochastic detector (a
  // simulated one's noise) reseeds from `episode_seed`, so an episode's detections do not
  // depend on which episodes ran before it in the process.
  virtual void reset(std::uint64_t /*episode_seed*/) {}
  virtual std::vector<Detection> detect(const DetectorInput& input) = 0;
};

}  // namespace qnav

#pragma once
#include "qnav/types/image.hpp"
#include "qnav/types/pose.hpp"

namespace qnav {

// o_t = (o_t^RGB, o_t^D) plus the pose x_t, as the navigation loop receives it. It holds no
// ground truth: instance masks stay inside the simulator and reach only the evaluator.
struct Observation {
  ImageRGB rgb;
  DepthImage depth;
  Pose pose;
  double time = 0.0;  // seconds since the episode started
};

}  // namespace qnav

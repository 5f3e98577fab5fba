#pragma once
#include <string>

namespace qnav {

// One 2D detection in an RGB frame (paper: YOLOE detections feeding the object layer).
struct Detection {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // box in pixels
  std::string label;                     // category label
  float score = 0;                       // detector confidence
};

}  // namespace qnav

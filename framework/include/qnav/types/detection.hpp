#pragma once
#include <string>

#include "qnav/types/image.hpp"

namespace qnav {

// One 2D detection in an RGB frame (paper: YOLOE detections feeding the object layer).
// A detection never carries a simulator instance id: even a simulated detector reports only
// what a real one could (box, mask, label, score).
struct Detection {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // box in pixels, [x0, x1) x [y0, y1)
  std::string label;                     // category label, e.g. "armchair" or COCO "couch"
  int label_id = -1;                     // index in a closed-set detector's vocabulary (-1: open vocabulary)
  float score = 0;                       // detector confidence in [0, 1]
  // Object pixels, the size of the frame (empty: the box only). The memory graph back-projects
  // these pixels with the depth image to estimate the object's 3D box (b^obj).
  MaskImage mask;

  float width() const { return x1 - x0; }
  float height() const { return y1 - y0; }
  float area() const { return width() * height(); }
};

}  // namespace qnav

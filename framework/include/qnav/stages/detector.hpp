#pragma once
#include <vector>

#include "qnav/plugin/plugin.hpp"
#include "qnav/types/detection.hpp"
#include "qnav/types/image.hpp"

namespace qnav {

// 2D object detection feeding the object layer of the memory graph (paper: YOLOE).
class Detector : public Plugin {
 public:
  static constexpr const char* kStageName = "detector";
  ~Detector() override;
  virtual std::vector<Detection> detect(const ImageRGB& rgb, const DepthImage& depth) = 0;
};

}  // namespace qnav

#pragma once
// The three encoders of the memory graph (paper, "Environment Memory Graph Update").
#include <string>
#include <vector>

#include "qnav/plugin/plugin.hpp"
#include "qnav/types/detection.hpp"
#include "qnav/types/image.hpp"

namespace qnav {

// r^obs_t and g^obs_t: a whole-frame visual embedding (paper: ResNet-18).
class ObservationEncoder : public Plugin {
 public:
  static constexpr const char* kStageName = "observation_encoder";
  ~ObservationEncoder() override;
  virtual std::vector<float> encode(const ImageRGB& rgb) = 0;
};

// r^obj_t: a visual feature of one detected object (paper: backbone features pooled in the box).
class ObjectEncoder : public Plugin {
 public:
  static constexpr const char* kStageName = "object_encoder";
  ~ObjectEncoder() override;
  virtual std::vector<float> encode(const ImageRGB& rgb, const Detection& detection) = 0;
};

// c^obj_t: a semantic embedding of a category label (paper: CLIP text encoder).
class LabelEncoder : public Plugin {
 public:
  static constexpr const char* kStageName = "label_encoder";
  ~LabelEncoder() override;
  virtual std::vector<float> encode(const std::string& label) = 0;
};

}  // namespace qnav

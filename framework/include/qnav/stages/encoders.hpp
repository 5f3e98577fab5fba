#pragma once
// The three encoders of the memory graph (paper, "Environment Memory Graph Update").
#include <string>
#include <vector>

#include "qnav/plugin/plugin.hpp"
#include "qnav/types/detection.hpp"
#include "qnav/types/image.hpp"

namespace qnav {

// r^obs_t and g^obs_t: a whole-frame visual embedding (paper: ResNet-18). The memory graph
// also uses it as the similarity encoder that decides when a new observation node is stored
// (cosine similarity), so embeddings should be comparable by cosine.
class ObservationEncoder : public Plugin {
 public:
  static constexpr const char* kStageName = "observation_encoder";
  ~ObservationEncoder() override;
  virtual std::vector<float> encode(const ImageRGB& rgb) = 0;
};

// r^obj_t: a visual feature of each detected object (paper: backbone features pooled in the
// box). All detections of one frame come in one call so that a backbone runs once per frame.
// Returns one vector per detection, in order, all of the same length.
class ObjectEncoder : public Plugin {
 public:
  static constexpr const char* kStageName = "object_encoder";
  ~ObjectEncoder() override;
  virtual std::vector<std::vector<float>> encode(const ImageRGB& rgb, const std::vector<Detection>& detections) = 0;
};

// c^obj_t: a semantic embedding of a category label (paper: CLIP text encoder).
class LabelEncoder : public Plugin {
 public:
  static constexpr const char* kStageName = "label_encoder";
  ~LabelEncoder() override;
  virtual std::vector<float> encode(const std::string& label) = 0;
};

}  // namespace qnav

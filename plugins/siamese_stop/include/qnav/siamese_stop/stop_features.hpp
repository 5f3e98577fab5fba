#pragma once
// What the learned stop looks at (paper, "Implementation Details": "a lightweight Siamese
// classifier following Modular ImageNav; it issues a stop signal once the target is
// confidently detected"). Every input is a frozen embedding or a number the navigation loop
// already has after a decision: the goal description (g^obs, r^obj_g, c^obj_g) and, for each
// detection of the current frame (a candidate), its object node's features and a few scalars.
// The trainer builds the same inputs from the same perception stages, so what the network is
// trained on is exactly what it sees at run time. No torch here.
#include <string>
#include <vector>

#include "qnav/memory/memory_graph.hpp"
#include "qnav/memory/perception.hpp"
#include "qnav/types/observation.hpp"

namespace qnav::siamese {

// The scalar inputs, in this order (kMatchCount only when the network was trained with a
// feature matcher).
enum ScalarFeature {
  kObservationSimilarity = 0,  // cos(g^obs, r^obs_t)
  kObjectSimilarity,           // cos(r^obj_g, r^obj) of the candidate's object node
  kSemanticSimilarity,         // cos(c^obj_g, c^obj); 0 without label embeddings
  kDetectionScore,             // the candidate detection's confidence
  kMaskShare,                  // the candidate's mask (or box) pixels / image pixels
  kMedianDepth,                // median depth under the mask, metres (camera max depth when none)
  kBoxDistance,                // camera to the object node's estimated 3D box, metres
  // What the memory graph has learnt of the node over all its sightings (the cues of the
  // hand-set goal_object stop): a frame's own crop may be blurred or cut, and a twin of the
  // goal's furniture model looks the same but stands in other surroundings.
  kRecognitionSimilarity,      // the best cos(r^obj_g, r^obj) over the node's sightings (MemoryGraph::recognition_visual)
  kContextSimilarity,          // the best context similarity to I_g's surroundings of the goal (-1: none)
  kMatchCount,                 // log(1 + matcher correspondences between I_g and the view)
};
constexpr int kBaseScalars = 9;
inline int scalar_count(bool matcher) { return kBaseScalars + (matcher ? 1 : 0); }
// The scalar's column name (pairs.csv), in ScalarFeature order.
const char* scalar_name(int feature);

// The input sizes a network is built for; they follow from the configured encoders.
struct FeatureSizes {
  int observation = 0;   // length of r^obs (= g^obs)
  int object = 0;        // length of r^obj (= r^obj_g)
  bool matcher = false;  // the matcher count is an input
  int scalars() const { return scalar_count(matcher); }
  bool operator==(const FeatureSizes& o) const {
    return observation == o.observation && object == o.object && matcher == o.matcher;
  }
};

// One candidate: a detection of the current frame and its object node.
struct CandidateFeatures {
  int object_node = -1;
  std::vector<float> object;   // r^obj of the object node
  std::vector<float> scalars;  // ScalarFeature order
  std::string description;     // "chair #3", for the stop's reason
};

// All inputs of one decision.
struct FrameFeatures {
  FeatureSizes sizes;              // what the vectors below hold
  std::vector<float> goal_observation;  // g^obs
  std::vector<float> observation;       // r^obs_t
  std::vector<float> goal_object;       // r^obj_g (zeros of the object size when I_g showed no object)
  std::vector<CandidateFeatures> candidates;
};

// The inputs for the frame `frame` of `observation` integrated into `memory`. `match_count`
// is the matcher's count between I_g and the view (ignored unless `matcher`); `max_depth`
// stands in for a mask without depth. Reads its arguments during the call only.
FrameFeatures frame_features(const MemoryGraph& memory, const FramePerception& frame, const Observation& observation,
                             bool matcher, int match_count, double max_depth);

// Mask (or box) pixels of a detection.
int detection_pixels(const Detection& detection);
// Fraction of the detection's mask (its box without one) on instance `id` of `ids`: the
// trainers' test that a detection lies on the goal (a candidate is positive at 0.5).
double detection_share_on(const Detection& detection, const InstanceImage& ids, int id);

}  // namespace qnav::siamese

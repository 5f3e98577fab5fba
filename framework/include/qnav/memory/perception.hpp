#pragma once
// The semantic half of one decision (paper, "Environment Memory Graph Update" and "Shortcut
// action nodes"): the detector and the three encoders turn a frame into memory-graph updates,
// the goal image I_g into the goal description, and the feature matcher into shortcut triggers
// whose suspected objects feed the object-inspection generators (Eq. 4). The navigation loop
// owns one; it reads only the pipeline's stages and the loop's own observations.
#include <cstdint>
#include <string>
#include <vector>

#include "qnav/memory/memory_graph.hpp"
#include "qnav/memory/memory_options.hpp"
#include "qnav/stages/node_generator.hpp"
#include "qnav/types/camera.hpp"
#include "qnav/types/observation.hpp"

namespace qnav {

class Pipeline;
class ObjectEncoder;

// What perception made of one frame.
struct FramePerception {
  int observation_node = -1;          // the frame's observation node (-1: no memory)
  std::vector<float> visual;          // the frame's own embedding r^obs_t (empty: no observation encoder)
  std::vector<Detection> detections;  // detections that entered the object layer
  std::vector<int> object_nodes;      // their object node ids, in order
  int match_count = -1;               // goal matcher correspondences (-1: matcher not run)
  bool shortcut_triggered = false;
};

class Perception {
 public:
  // Stages come from `pipeline` (any may be null); `memory` is updated in place. Both must
  // outlive this object.
  Perception(Pipeline& pipeline, MemoryGraph& memory);

  // True when the pipeline has a detector or an observation encoder: the memory is built.
  bool active() const;
  // A new episode: clears the memory and the suspects, detects and encodes I_g.
  // `episode_seed` reseeds stochastic detectors (simulated noise) per episode.
  void reset(const ImageRGB& goal_image, std::uint64_t episode_seed);
  // Integrates one frame into the memory. `step` is the decision index.
  FramePerception observe(const Observation& observation, int step);
  // The shortcut trigger at a decision: when the matcher's count between I_g and the view
  // reaches shortcut.min_count, the object node linked to the current observation node most
  // similar to the goal object becomes (or stays) a suspect.
  void update_shortcuts(const Observation& observation, FramePerception& frame);
  // A shortcut node generated for object node `object` was flown to and the stop did not fire.
  void inspected(int object);
  // Object node `object` is a suspect from now on, however often it was inspected and however
  // the shortcut trigger ranks it (the loop's last resort, StopCriterion::last_resort).
  void insist(int object);
  const std::vector<SuspectedObject>& suspects() const { return suspects_; }

 private:
  Pipeline& p_;
  MemoryGraph& memory_;
  CameraModel camera_;
  ShortcutOptions shortcut_;
  ImageRGB goal_image_;
  std::vector<SuspectedObject> suspects_;
  std::vector<int> inspections_;  // per object node id
};

// The goal object among the detections of I_g (memory.goal_object):
//  - centred: the largest box whose centre lies within memory.goal_centre_tolerance of its
//    half-width from the image's centre column and that lies wholly inside the image; else the
//    largest centred one; -1 when no box is centred;
//  - spanning (the earlier rule): the largest box that spans the centre column and lies wholly
//    inside the image; else the largest spanning it; else the largest; -1 when there is none.
int goal_object_index(const std::vector<Detection>& detections, int width, int height, const MemoryOptions& options);

// The surroundings of detection `d` in a width x height image: kContextStrips boxes (without
// masks) left of it, right of it, above and below it, each `scale` times the box's width (left,
// right) or height (above, below) and as long as the box's side, clipped to the image. A strip
// clipped to less than 2 pixels across comes back with zero area.
std::vector<Detection> context_strips(const Detection& d, int width, int height, double scale);

// The context feature of each detection: the object encoder's features of its context strips,
// concatenated in strip order, zeros for a strip of zero area; empty when every strip has zero
// area. One encoder call for all strips of the frame.
std::vector<std::vector<float>> encode_contexts(ObjectEncoder& encoder, const ImageRGB& rgb,
                                                const std::vector<Detection>& detections, double scale);

// The goal description of I_g ("the goal image is processed by the same detector and
// encoders"): reseeds the detector with `episode_seed`, detects, keeps the detections with at
// least memory.min_detection_score, picks the goal object (goal_object_index) and encodes g^obs,
// r^obj_g and c^obj_g with whichever encoders the pipeline has. `kept`, when given, receives
// the detections the choice was made among (the perception report reads them).
GoalDescription describe_goal(Pipeline& pipeline, const ImageRGB& goal_image, std::uint64_t episode_seed,
                              std::vector<Detection>* kept = nullptr);

}  // namespace qnav

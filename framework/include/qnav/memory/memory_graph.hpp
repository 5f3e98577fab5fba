#pragma once
// The environment memory graph (paper, "Environment Memory Graph Update", Eq. 1 and 2): an
// object layer and an observation layer, object–observation edges weighted by Euclidean
// distance, and observation nodes linked in temporal order. One framework type that the loop
// updates and that node generators, selection policies and stop criteria read, so a new policy
// and a new generator see the same graph. Action nodes link into it through
// ActionNode::observation_node (an ObservationNode::id).
#include <Eigen/Geometry>
#include <iosfwd>
#include <string>
#include <vector>

#include "qnav/memory/memory_options.hpp"
#include "qnav/types/detection.hpp"
#include "qnav/types/pose.hpp"

namespace qnav {

// Cosine similarity of two feature vectors; 0 when either is empty or all zero. Throws
// qnav::Error when both are non-empty and their lengths differ (two encoders mixed up).
double cosine_similarity(const std::vector<float>& a, const std::vector<float>& b);

// Strips in a context feature: left of the box, right of it, above it and below it.
inline constexpr int kContextStrips = 4;

// Similarity of two context features (the concatenated features of `blocks` strips around a
// detection, Perception's context_strips): the mean cosine over the strips present in both
// (a strip clipped away by the image border is all zeros), and how many strips that is.
struct ContextMatch {
  double similarity = -1.0;  // -1 when no strip is in both
  int strips = 0;
};
ContextMatch context_match(const std::vector<float>& a, const std::vector<float>& b, int blocks);
inline double context_similarity(const std::vector<float>& a, const std::vector<float>& b, int blocks) {
  return context_match(a, b, blocks).similarity;
}
// Strips of a context feature that are present (not all zeros).
int context_strips_present(const std::vector<float>& context, int blocks);

// One label the detector gave an object node, with the summed scores of the detections that
// gave it (MemoryOptions::vote_labels).
struct LabelVote {
  std::string label;
  int label_id = -1;
  std::vector<float> semantic;  // the label's embedding c^obj
  double score = 0.0;
};

// f^obj_t = (r^obj_t, r^obj_g, c^obj_t, c^obj_g, b^obj_t) of Eq. 1. The goal parts (r^obj_g,
// c^obj_g) are shared by all nodes and live in GoalDescription; each node keeps its
// similarities to them.
struct ObjectNode {
  int id = -1;
  std::string label;                 // the detector's category label (the vote's winner, or the kept detection's)
  int label_id = -1;
  std::vector<LabelVote> label_votes;  // every label this node was detected as
  std::vector<float> visual;         // r^obj_t, from the highest-confidence detection so far
  std::vector<float> semantic;       // c^obj_t, of `label`
  Eigen::AlignedBox3d box;           // world frame, from back-projected mask pixels
  Eigen::Vector3d size() const { return box.sizes(); }  // b^obj_t
  double confidence = 0.0;           // score of the detection whose features are kept
  int sightings = 0;                 // detections merged into this node
  int first_step = -1, last_step = -1;
  double visual_similarity = 0.0;    // cos(r^obj_t, r^obj_g)
  // The largest cos(r^obj, r^obj_g) over the node's sightings. I_g shows the goal from one
  // viewpoint, and the sighting from a like viewpoint matches it best, while the kept feature
  // (the highest-confidence detection) may be from another side (MemoryOptions::recognition_view).
  double best_visual_similarity = 0.0;
  double semantic_similarity = 0.0;  // cos(c^obj_t, c^obj_g)
  // The largest context similarity (the strips around the detection against those around the
  // goal object in I_g) over the node's sightings that showed enough of the surroundings
  // (MemoryGraph::context_strips_required strips in common with I_g's); -1 when none did, or
  // when there are no context features (MemoryOptions::context_scale 0, no object encoder, no
  // goal object). The sighting from a viewpoint like I_g's matches best, and an identical
  // instance elsewhere has other surroundings.
  double best_context_similarity = -1.0;
};

// f^obs_t = (r^obs_t, g^obs_t, c^obs_t) of Eq. 2; g^obs_t (the goal image's embedding) is in
// GoalDescription, each node keeps its similarity to it.
struct ObservationNode {
  int id = -1;
  std::vector<float> visual;       // r^obs_t
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // c^obs_t
  double yaw = 0.0;
  int step = -1;                   // decision at which it was stored
  double goal_similarity = 0.0;    // cos(r^obs_t, g^obs)
};

// "Edges between the object and observation layers associate detected objects with the
// viewpoints from which they were observed. The edge feature is the Euclidean distance."
struct ObjectObservationEdge {
  int object = -1, observation = -1;
  double distance = 0.0;
};

// What is known of the goal: I_g through the same detector and encoders as every frame.
struct GoalDescription {
  std::vector<float> visual;         // g^obs: the goal image's whole-frame embedding
  bool has_object = false;           // the goal-object rule found the goal object in I_g
  Detection object;                  // the goal object (goal_object_index, memory.goal_object)
  std::vector<float> object_visual;  // r^obj_g
  std::vector<float> semantic;       // c^obj_g
  std::vector<float> object_context; // the goal object's surroundings in I_g (context strips)
};

// One detection ready for the object layer: its features and back-projected box.
struct ObjectEvidence {
  Detection detection;
  std::vector<float> visual;
  std::vector<float> semantic;
  std::vector<float> context;  // its surroundings (context strips), empty when not computed
  Eigen::AlignedBox3d box;
};

class MemoryGraph {
 public:
  explicit MemoryGraph(MemoryOptions options = {});

  // Forgets everything (a new episode).
  void reset();
  void set_goal(GoalDescription goal);
  const GoalDescription& goal() const { return goal_; }

  // Observation layer update for a frame taken at `pose` with embedding `visual`: stores a new
  // node unless a node within observation_radius is at least observation_similarity similar,
  // and returns the id of the node the frame belongs to (the current observation node). A new
  // node is linked to the previous current node (temporal edge).
  int add_observation(const std::vector<float>& visual, const Pose& pose, int step);
  // Object layer update: merges each piece of evidence into a matching node (keeping the
  // features of the higher-confidence detection, growing the box) or adds a node, and links
  // it to observation node `observation`. Returns the object node id of each evidence.
  std::vector<int> add_objects(const std::vector<ObjectEvidence>& evidence, int observation, int step);

  const std::vector<ObjectNode>& objects() const { return objects_; }
  const std::vector<ObservationNode>& observations() const { return observations_; }
  const std::vector<ObjectObservationEdge>& object_edges() const { return object_edges_; }
  // Temporal edges (previous, next) between observation nodes.
  const std::vector<std::pair<int, int>>& temporal_edges() const { return temporal_edges_; }
  int current_observation() const { return current_; }
  // Object nodes linked to observation node `id`.
  std::vector<int> objects_seen_from(int observation) const;
  // The combined goal similarity of an object node used for retrieval and stopping: visual
  // similarity, plus the semantic one where both embeddings exist and are not all zero (their
  // mean).
  double goal_similarity(const ObjectNode& node) const;
  // The visual similarity that recognises the goal instance: the kept feature's or the best
  // sighting's (MemoryOptions::recognition_view), and the goal similarity made with it. The
  // shortcut recognition trigger, the suspect retrieval and the goal_object stop read these;
  // goal_similarity() stays the paper's node feature (the learned policy's input).
  double recognition_visual(const ObjectNode& node) const;
  double recognition_similarity(const ObjectNode& node) const;
  // Both the node and the goal object have a label embedding that is not all zero (an encoder
  // returns zeros for a label it cannot embed).
  bool has_semantic(const ObjectNode& node) const;
  // The goal object has a context feature (MemoryOptions::context_scale > 0 and an object
  // encoder): a node's best_context_similarity of -1 then means it was never seen with enough
  // of its surroundings, not that context is unavailable.
  bool has_context() const { return context_strips_required() > 0; }
  // Strips a sighting must share with I_g's goal object for its context similarity to count:
  // MemoryOptions::context_min_strips, or all of I_g's when it has fewer; 0 without a goal context.
  int context_strips_required() const;
  const MemoryOptions& options() const { return options_; }

  // The graph as JSON (nodes with features, edges, goal), for debugging and as the data the
  // learned policy trains on. `features` false leaves the feature vectors out.
  void write_json(std::ostream& out, bool features = true) const;

 private:
  void link(int object, int observation);
  MemoryOptions options_;
  GoalDescription goal_;
  std::vector<ObjectNode> objects_;
  std::vector<ObservationNode> observations_;
  std::vector<ObjectObservationEdge> object_edges_;
  std::vector<std::pair<int, int>> temporal_edges_;
  int current_ = -1;
};

}  // namespace qnav

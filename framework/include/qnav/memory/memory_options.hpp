#pragma once
// Update rules of the environment memory graph (paper, "Environment Memory Graph Update") and
// of the shortcut-node trigger ("Shortcut action nodes"). The defaults here are the single
// source of the `memory:` and `shortcut:` config sections' defaults.
namespace qnav {

struct MemoryOptions {
  // Frames along a flight that also go through perception (detector, encoders, memory update):
  // every n-th one; 0 = only the frame each decision is taken from (the paper's step t).
  int frame_stride = 0;
  // Observation layer: a frame becomes a new observation node when its embedding's cosine
  // similarity to every stored node within `observation_radius` is below this ("if the
  // similarity score falls below a predefined threshold").
  double observation_similarity = 0.9;
  // Only stored nodes this close (metres) are compared: a white wall in another room must not
  // absorb the frame, or its objects would be linked to a far viewpoint.
  double observation_radius = 1.5;
  // Object layer: detections below this score are ignored.
  double min_detection_score = 0.25;
  // Detections whose mask (or box) has fewer valid depth pixels are ignored.
  int min_object_pixels = 30;
  // Objects farther than this (median depth, metres) are ignored: their boxes are too coarse.
  double max_object_depth = 6.0;
  // Back-projection: mask pixels farther than this from the mask's median depth are outliers
  // (background seen through a chair, the wall behind a lamp), metres.
  double depth_band = 0.6;
  // The box spans these percentiles of the kept points on each axis (robust to stray pixels).
  double box_percentile = 0.05;
  // A detection merges into an existing object node when their boxes overlap or their centres
  // are within `merge_distance` metres, and their visual features' cosine similarity is at
  // least `merge_similarity`.
  double merge_distance = 0.5;
  double merge_similarity = 0.5;
  // Only observation–object edges shorter than this are kept, metres (every detection is
  // within max_object_depth of its frame anyway).
  double max_edge_distance = 8.0;
  // Which visual similarity to the goal object recognises the goal instance (shortcut trigger,
  // suspect retrieval, goal_object stop): true = the best over the node's sightings, false =
  // the kept (highest-confidence) detection's, as the node's features are.
  bool recognise_best_view = true;
  // An object node's label (and its embedding c^obj) is the one with the largest summed
  // detection score over its sightings (true), or the kept highest-confidence detection's
  // (false, the paper's rule for every feature). A detector confuses related categories on
  // single frames; the vote over several sightings mostly undoes it.
  bool vote_labels = true;
  // The goal object of I_g (goal_object_index). Goal images are taken by a level camera facing
  // the goal's centre, so the goal's box is centred on the image's centre column: measured on
  // the 120 train goal images, the goal's visible box centre lies at most 0.30 of its
  // half-width from that column (95%: 0.19). With `goal_object_centred`, a box whose centre is
  // farther than `goal_centre_tolerance` half-widths from it is never the goal object, and when
  // no box is centred there is none: searching for an object that cannot be the goal only
  // leads to confident wrong stops. false: the earlier rule (any box spanning the column, else
  // the largest anywhere).
  bool goal_object_centred = true;
  double goal_centre_tolerance = 0.4;
  // The surroundings of each detection (context_strips): four strips beside its box (left,
  // right, above, below), each `context_scale` times the box's width or height, encoded by
  // the object encoder. Two instances of one furniture model look alike, their surroundings do
  // not; the object node keeps the best context similarity to the goal object's surroundings in
  // I_g over its sightings. 0 turns it off.
  double context_scale = 1.0;
  // A sighting's context counts only when it shares at least this many strips with I_g's
  // goal object (all of I_g's when it has fewer; a strip the image border clips away is not
  // there): up close a large object fills the view, what is left of its surroundings is one
  // strip of floor or wall, and a plain surface matches any plain surface. 1: the earlier rule.
  int context_min_strips = 3;
};

// When the matcher fires, the suspected goal object is retrieved from the memory (Eq. 4's input).
struct ShortcutOptions {
  // What makes an object a suspect: the paper's feature-matching count between I_g and the
  // view (`match_trigger`), and/or the memory's recognition of a detection in the view as the
  // goal object (`recognition_trigger`: goal similarity at least recognition_similarity), the
  // goal-detection module a FUEL-style baseline adds.
  bool match_trigger = true;
  bool recognition_trigger = false;
  double recognition_similarity = 0.9;
  // Correspondences between I_g and the current view that trigger a shortcut (paper: "if the
  // number of matched keypoints exceeds a predefined threshold").
  int min_count = 20;
  bool count_inliers = true;  // count RANSAC inliers (true) or putative matches
  // The retrieved object (the one linked to the current observation node most similar to the
  // goal object) must be at least this similar to be suspected.
  double min_similarity = 0.3;
  // A suspect whose inspection viewpoints were flown this many times without the stop firing
  // is dropped (it was not the goal).
  int max_inspections = 2;
  int max_suspects = 3;  // suspects kept at once (the most similar)
};

}  // namespace qnav

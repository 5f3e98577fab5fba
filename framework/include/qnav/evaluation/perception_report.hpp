#pragma once
// The perception report (`qnav perception`): a config's detector run on rendered views of the
// test episodes and compared with the simulator's instance masks at the same poses (rules in
// perception_matching.hpp). Views are placed by Environment::observe_at, flying nothing: per
// episode the start view, then views near the goal instance (looking at it) and along the
// straight line start -> goal at flying height (looking along it), drawn from a generator
// seeded by the episode id, so every config sees the same frames.
#include <cstdint>
#include <string>
#include <vector>

#include "qnav/episode_io.hpp"
#include "qnav/evaluation/metrics.hpp"
#include "qnav/evaluation/perception_matching.hpp"
#include "qnav/types/pose.hpp"

namespace qnav {

class GroundTruth;
class Pipeline;

struct PerceptionViewOptions {
  // Views per episode besides the start view: half near the goal (rounded up), half on the line.
  int frames = 6;
  double flying_height = 1.2;  // metres above the floor (z) of every sampled view
  double goal_min_distance = 1.0, goal_max_distance = 2.5;  // from the goal instance's box, metres
  double min_clearance = 0.3;  // to the nearest surface, metres (body radius + margin)
  int tries = 60;              // candidate positions per view before it is skipped
  std::uint64_t seed = 0;      // mixed with the episode id
};

// The sampled views of one episode (the start view is not among them). A view that finds no
// free position within `tries` is left out; `skipped` counts those.
std::vector<Pose> perception_views(const Episode& episode, const GroundTruth& truth,
                                   const PerceptionViewOptions& options, int* skipped = nullptr);

struct PerceptionReportOptions {
  PerceptionViewOptions views;
  MatchOptions match;    // match.min_pixels is replaced by the ground truth's min_visible_pixels
  int max_episodes = 0;  // 0 = all
  // "open", "coco80", or "auto": coco80 when the detector reports class ids (Detection::label_id
  // >= 0), else open.
  std::string vocabulary = "auto";
  bool progress = true;
};

struct PerceptionReport {
  std::string name;                  // the config's file stem
  std::string detector;              // the detector's plugin type
  std::vector<OracleStage> oracles;  // of the whole pipeline
  bool detector_is_oracle = false;
  LabelVocabulary vocabulary = LabelVocabulary::open;
  double min_score = 0.0;  // memory.min_detection_score: detections below it never reach the memory
  int episodes = 0, frames = 0, skipped_views = 0;
  PerceptionTally tally;
};

// Runs the pipeline's detector on the views of the dataset's episodes. Needs an environment
// with ground truth and observe_at, and a detector (Error naming the key otherwise).
PerceptionReport run_perception_report(Pipeline& pipeline, const Dataset& dataset, const std::string& name,
                                       const PerceptionReportOptions& options);

// Markdown: one table per config (category, present, found, recall, detections, correct,
// precision), overall micro-averaged; oracle detectors marked.
std::string perception_markdown(const std::vector<PerceptionReport>& reports);
// config,category,in_vocabulary,present,found,recall,detections,correct,precision (one
// "overall" row per config).
std::string perception_csv(const std::vector<PerceptionReport>& reports);

}  // namespace qnav

#pragma once
// The perception report (`qnav perception`): a config's detector run on rendered views of the
// test episodes and compared with the simulator's instance masks at the same poses (rules in
// perception_matching.hpp). Views are placed by Environment::observe_at, flying nothing: per
// episode the start view, then views near the goal instance (looking at it) and along the
// straight line start -> goal at flying height (looking along it), drawn from a generator
// seeded by the episode id, so every config sees the same frames.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "qnav/episode_io.hpp"
#include "qnav/evaluation/metrics.hpp"
#include "qnav/evaluation/perception_matching.hpp"
#include "qnav/memory/memory_graph.hpp"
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
  std::filesystem::path dataset_dir;  // where the episodes' goal images are (Environment::goal_image)
  MatchOptions match;    // match.min_pixels is replaced by the ground truth's min_visible_pixels
  int max_episodes = 0;  // 0 = all
  // "open", "coco80", or "auto": coco80 when the detector reports class ids (Detection::label_id
  // >= 0), else open.
  std::string vocabulary = "auto";
  bool progress = true;
};

// What the goal-object rule made of one episode's goal image I_g, judged against the goal
// instance's visible pixels in it (GroundTruth::goal_instance_image). The detector is seeded
// as in the episode (episode_seed), so this is the goal description the episode searched for.
enum class GoalOutcome {
  correct,           // the chosen box is the goal's (IoU >= match.min_iou), its label stands for the category
  wrong_label,       // the goal's box under another category
  other_detected,    // another object chosen although a detection was on the goal (the rule's error)
  other_missed,      // another object chosen; no detection was on the goal (the detector's miss)
  none,              // no detection kept: no goal object
};
const char* to_string(GoalOutcome outcome);

struct GoalDescriptionRecord {
  std::string episode_id, category;
  GoalOutcome outcome = GoalOutcome::none;
  std::string label;        // the chosen detection's (empty: none)
  double iou = 0.0;         // of the chosen box with the goal's visible box
  float goal_box[4] = {0, 0, 0, 0};  // x0, y0, x1, y1 of the goal's visible pixels in I_g
  float chosen_box[4] = {0, 0, 0, 0};
  int detections = 0;       // kept detections of I_g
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
  std::vector<GoalDescriptionRecord> goals;  // one per episode
  double goal_iou = 0.5;                     // the box IoU the goal descriptions were judged with
  int goal_count(GoalOutcome outcome) const;
};

// Runs the pipeline's detector on the views of the dataset's episodes. Needs an environment
// with ground truth and observe_at, and a detector (Error naming the key otherwise).
PerceptionReport run_perception_report(Pipeline& pipeline, const Dataset& dataset, const std::string& name,
                                       const PerceptionReportOptions& options);

// Judges a goal description against the goal's visible pixels in I_g (`goal_ids`).
GoalDescriptionRecord judge_goal_description(const std::string& episode_id, int goal_id, const std::string& category,
                                             const InstanceImage& goal_ids, const GoalDescription& goal,
                                             const std::vector<Detection>& kept, LabelVocabulary vocabulary,
                                             double min_iou);

// Markdown: one table per config (category, present, found, recall, detections, correct,
// precision), overall micro-averaged; then the goal descriptions (outcome counts, and the
// episodes whose goal object was not the goal); oracle detectors marked.
std::string perception_markdown(const std::vector<PerceptionReport>& reports);
// config,category,in_vocabulary,present,found,recall,detections,correct,precision (one
// "overall" row per config).
std::string perception_csv(const std::vector<PerceptionReport>& reports);
// config,episode,category,outcome,label,iou,detections,goal box,chosen box: one row per episode.
std::string goal_descriptions_csv(const std::vector<PerceptionReport>& reports);

}  // namespace qnav

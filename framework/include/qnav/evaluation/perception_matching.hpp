#pragma once
// The arithmetic of the perception report: which simulator instances a frame shows, which
// detections find them, and the precision and recall that follow. The detector feeds the
// object layer of the memory graph (paper, "Environment Memory Graph Update"); this measures
// how well it does so, apart from navigation.
//
// Rules (docs/perception_report.md):
//  - an instance is present in a frame when it has at least `min_pixels` visible pixels (the
//    simulator's "the instance appears in the observation", 150); its box is the box of its
//    visible pixels. Instances with fewer (but some) visible pixels are ignored: a detection
//    of one counts neither for nor against the detector.
//  - a detection matches an instance when the IoU of their boxes is at least `min_iou` and its
//    label stands for the instance's category under the detector's vocabulary. Detections are
//    taken by descending score, each matching the unmatched present instance of highest IoU
//    (one detection per instance; a second detection of a found instance is a false positive).
//  - categories a vocabulary cannot name (COCO-80 has no "wardrobe") are "not in vocabulary":
//    their instances are counted but left out of that detector's recall.
#include <map>
#include <string>
#include <vector>

#include "qnav/types/detection.hpp"
#include "qnav/types/image.hpp"

namespace qnav {

class GroundTruth;

// How a detector's labels relate to the simulator's categories.
enum class LabelVocabulary {
  open,    // open vocabulary: a label is a category name (the simulated detector, YOLOE's prompts)
  coco80,  // the 80 COCO classes of a closed-set detector, through coco_category_table()
};
const char* to_string(LabelVocabulary v);
// "open" or "coco80"; throws qnav::Error naming the accepted values otherwise.
LabelVocabulary label_vocabulary_from_string(const std::string& name);

// COCO-80 class name -> the simulator categories it stands for. COCO classes that name no
// furnishing of the simulator (person, car, cup, ...) are absent.
const std::map<std::string, std::vector<std::string>>& coco_category_table();
// The categories `label` stands for: {label} in the open vocabulary, the table's entry for
// COCO-80 (empty when the class has no counterpart).
std::vector<std::string> label_categories(const std::string& label, LabelVocabulary vocabulary);
// Whether some label of the vocabulary stands for `category` (always true for open).
bool in_vocabulary(const std::string& category, LabelVocabulary vocabulary);

// One instance seen in a frame: its visible pixels and their box, [x0, x1) x [y0, y1).
struct VisibleInstance {
  int id = -1;
  std::string category;
  int pixels = 0;
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};
// Every instance with a visible pixel in `ids`, in id order; categories from `truth`
// (instances the scene does not list, or without a category, are left out).
std::vector<VisibleInstance> visible_instances(const InstanceImage& ids, const GroundTruth& truth);

double box_iou(float ax0, float ay0, float ax1, float ay1, float bx0, float by0, float bx1, float by1);

struct MatchOptions {
  int min_pixels = 150;  // visible pixels for "present" (GroundTruth::min_visible_pixels)
  double min_iou = 0.5;  // box IoU for a match
};

// Counts of one category, or of all (micro-averaged sums).
struct PerceptionCounts {
  int present = 0;     // present instances, summed over frames
  int found = 0;       // of those, matched by a detection (recall's numerator)
  int detections = 0;  // detections attributed to the category (precision's denominator)
  int correct = 0;     // of those, matched to a present instance
  double recall() const { return present ? static_cast<double>(found) / present : 0.0; }
  double precision() const { return detections ? static_cast<double>(correct) / detections : 0.0; }
};

// What a detector did over many frames. A matched detection counts for its instance's
// category; an unmatched one for the first category its label stands for, or for the label
// itself (as "label (no category)") when it stands for none.
struct PerceptionTally {
  std::map<std::string, PerceptionCounts> categories;
  std::map<std::string, bool> category_in_vocabulary;  // per key of `categories`
  PerceptionCounts overall;                            // in-vocabulary instances only; every counted detection
  int ignored_detections = 0;                          // matched only instances below min_pixels
  int frames = 0;
};

// Matches one frame's detections against its visible instances and adds the counts.
void tally_frame(const std::vector<Detection>& detections, const std::vector<VisibleInstance>& instances,
                 LabelVocabulary vocabulary, const MatchOptions& options, PerceptionTally& tally);

}  // namespace qnav

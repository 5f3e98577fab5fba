// The perception report's arithmetic on hand-made instance images and detections: present and
// ignored instances, IoU, one detection per instance, label vocabularies, micro averages, and
// the judgement of the goal object chosen in I_g.
#include "qnav/evaluation/perception_report.hpp"

#include <gtest/gtest.h>

#include "qnav/error.hpp"
#include "qnav/evaluation/perception_matching.hpp"
#include "qnav/ground_truth.hpp"
#include "stub_ground_truth.hpp"

using namespace qnav;

namespace {

// Ground truth that knows its instances' categories and nothing else.
class ListedInstances final : public test::StubGroundTruth {
 public:
  explicit ListedInstances(std::vector<ObjectInstance> instances) { objects = std::move(instances); }
};

ObjectInstance instance(int id, const std::string& category) {
  ObjectInstance i;
  i.id = id;
  i.category = category;
  return i;
}

void fill(InstanceImage& ids, int id, int u0, int v0, int u1, int v1) {
  for (int v = v0; v < v1; ++v)
    for (int u = u0; u < u1; ++u) *ids.at(u, v) = id;
}

Detection detection(float x0, float y0, float x1, float y1, const std::string& label, float score, int label_id = -1) {
  Detection d;
  d.x0 = x0, d.y0 = y0, d.x1 = x1, d.y1 = y1;
  d.label = label;
  d.score = score;
  d.label_id = label_id;
  return d;
}

TEST(PerceptionMatching, BoxIou) {
  EXPECT_DOUBLE_EQ(box_iou(0, 0, 10, 10, 0, 0, 10, 10), 1.0);
  EXPECT_DOUBLE_EQ(box_iou(0, 0, 10, 10, 5, 0, 15, 10), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(box_iou(0, 0, 10, 10, 20, 20, 30, 30), 0.0);
  EXPECT_DOUBLE_EQ(box_iou(0, 0, 0, 0, 0, 0, 0, 0), 0.0);
}

TEST(PerceptionMatching, VisibleInstancesHaveThePixelsAndBoxOfTheMask) {
  const ListedInstances truth({instance(1, "sofa"), instance(2, "chair"), instance(4, "")});
  InstanceImage ids(64, 64, -1);
  fill(ids, 1, 0, 0, 20, 10);    // 200 px, box [0,20)x[0,10)
  fill(ids, 2, 30, 30, 35, 36);  // 30 px
  fill(ids, 3, 50, 50, 60, 60);  // not in the scene's list
  fill(ids, 4, 40, 0, 50, 10);   // no category
  const auto seen = visible_instances(ids, truth);
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0].id, 1);
  EXPECT_EQ(seen[0].category, "sofa");
  EXPECT_EQ(seen[0].pixels, 200);
  EXPECT_FLOAT_EQ(seen[0].x0, 0);
  EXPECT_FLOAT_EQ(seen[0].x1, 20);
  EXPECT_FLOAT_EQ(seen[0].y1, 10);
  EXPECT_EQ(seen[1].pixels, 30);
  EXPECT_FLOAT_EQ(seen[1].x0, 30);
  EXPECT_FLOAT_EQ(seen[1].y1, 36);
}

// One frame: a sofa (present), a chair (present), a plant too small to count, a wardrobe.
std::vector<VisibleInstance> frame_instances() {
  auto v = [](int id, const std::string& c, int px, float x0, float y0, float x1, float y1) {
    VisibleInstance i;
    i.id = id, i.category = c, i.pixels = px, i.x0 = x0, i.y0 = y0, i.x1 = x1, i.y1 = y1;
    return i;
  };
  return {v(1, "sofa", 2000, 0, 0, 100, 50), v(2, "chair", 400, 120, 0, 140, 40), v(3, "plant", 90, 200, 200, 210, 210),
          v(4, "wardrobe", 3000, 150, 100, 250, 250)};
}

TEST(PerceptionMatching, OpenVocabularyCountsEveryRule) {
  const std::vector<Detection> dets = {
      detection(0, 0, 100, 45, "sofa", 0.9f),        // IoU 0.9: found
      detection(5, 0, 100, 50, "sofa", 0.5f),        // the same sofa again: a false positive
      detection(120, 0, 140, 40, "armchair", 0.8f),  // right box, wrong category: false positive
      detection(200, 200, 210, 210, "plant", 0.7f),  // the plant below 150 px: ignored
      detection(0, 200, 20, 220, "lamp", 0.6f),      // nothing there: false positive
  };
  PerceptionTally t;
  tally_frame(dets, frame_instances(), LabelVocabulary::open, MatchOptions{}, t);
  EXPECT_EQ(t.frames, 1);
  EXPECT_EQ(t.ignored_detections, 1);
  EXPECT_EQ(t.categories.count("plant"), 0u);  // never present, no detection counted
  const PerceptionCounts& sofa = t.categories.at("sofa");
  EXPECT_EQ(sofa.present, 1);
  EXPECT_EQ(sofa.found, 1);
  EXPECT_EQ(sofa.detections, 2);
  EXPECT_EQ(sofa.correct, 1);
  EXPECT_DOUBLE_EQ(sofa.precision(), 0.5);
  EXPECT_EQ(t.categories.at("chair").found, 0);
  EXPECT_EQ(t.categories.at("armchair").detections, 1);
  EXPECT_EQ(t.categories.at("armchair").present, 0);
  EXPECT_EQ(t.categories.at("lamp").detections, 1);
  EXPECT_EQ(t.categories.at("wardrobe").present, 1);
  EXPECT_TRUE(t.category_in_vocabulary.at("wardrobe"));
  // Micro averages: 3 present (sofa, chair, wardrobe), 1 found; 4 counted detections, 1 correct.
  EXPECT_EQ(t.overall.present, 3);
  EXPECT_EQ(t.overall.found, 1);
  EXPECT_EQ(t.overall.detections, 4);
  EXPECT_EQ(t.overall.correct, 1);
  EXPECT_DOUBLE_EQ(t.overall.recall(), 1.0 / 3);
  EXPECT_DOUBLE_EQ(t.overall.precision(), 0.25);
}

TEST(PerceptionMatching, TheHigherScoreTakesTheInstance) {
  // Two detections of one sofa: the higher score (listed second) is the match, whatever its IoU.
  const std::vector<Detection> dets = {detection(0, 0, 100, 50, "sofa", 0.4f), detection(0, 0, 100, 30, "sofa", 0.9f)};
  PerceptionTally t;
  tally_frame(dets, frame_instances(), LabelVocabulary::open, MatchOptions{}, t);
  EXPECT_EQ(t.categories.at("sofa").correct, 1);
  EXPECT_EQ(t.categories.at("sofa").detections, 2);
  // A stricter IoU: the 0.6-IoU box no longer matches, the full box (lower score) does.
  PerceptionTally strict;
  MatchOptions o;
  o.min_iou = 0.7;
  tally_frame(dets, frame_instances(), LabelVocabulary::open, o, strict);
  EXPECT_EQ(strict.categories.at("sofa").correct, 1);
  EXPECT_EQ(strict.overall.detections, 2);
}

TEST(PerceptionMatching, CocoLabelsGoThroughTheTable) {
  EXPECT_EQ(label_categories("couch", LabelVocabulary::coco80), std::vector<std::string>{"sofa"});
  EXPECT_EQ(label_categories("chair", LabelVocabulary::coco80), (std::vector<std::string>{"chair", "armchair"}));
  EXPECT_EQ(label_categories("potted plant", LabelVocabulary::coco80), std::vector<std::string>{"plant"});
  EXPECT_EQ(label_categories("laptop", LabelVocabulary::coco80), std::vector<std::string>{"computer"});
  EXPECT_TRUE(label_categories("person", LabelVocabulary::coco80).empty());
  EXPECT_EQ(label_categories("couch", LabelVocabulary::open), std::vector<std::string>{"couch"});
  EXPECT_TRUE(in_vocabulary("table", LabelVocabulary::coco80));
  EXPECT_FALSE(in_vocabulary("wardrobe", LabelVocabulary::coco80));
  EXPECT_TRUE(in_vocabulary("wardrobe", LabelVocabulary::open));
  EXPECT_EQ(label_vocabulary_from_string("coco80"), LabelVocabulary::coco80);
  EXPECT_THROW(label_vocabulary_from_string("coco"), Error);

  const std::vector<Detection> dets = {
      detection(0, 0, 100, 45, "couch", 0.6f, 57),       // the sofa
      detection(120, 0, 140, 40, "chair", 0.5f, 56),     // the chair
      detection(150, 100, 250, 250, "person", 0.4f, 0),  // over the wardrobe: no category
      detection(0, 0, 100, 50, "sofa", 0.3f),            // not a COCO name: stands for nothing
  };
  PerceptionTally t;
  tally_frame(dets, frame_instances(), LabelVocabulary::coco80, MatchOptions{}, t);
  EXPECT_EQ(t.categories.at("sofa").found, 1);
  EXPECT_EQ(t.categories.at("chair").found, 1);
  EXPECT_EQ(t.categories.at("wardrobe").present, 1);
  EXPECT_FALSE(t.category_in_vocabulary.at("wardrobe"));
  EXPECT_EQ(t.categories.at("person (no category)").detections, 1);
  EXPECT_EQ(t.categories.at("sofa (no category)").detections, 1);
  // The wardrobe is out of COCO-80's reach: recall over the sofa and the chair only.
  EXPECT_EQ(t.overall.present, 2);
  EXPECT_DOUBLE_EQ(t.overall.recall(), 1.0);
  EXPECT_DOUBLE_EQ(t.overall.precision(), 0.5);
}

TEST(PerceptionReport, TablesMarkOracleDetectorsAndVocabularyGaps) {
  PerceptionReport r;
  r.name = "ours_greedy";
  r.detector = "simulated";
  r.detector_is_oracle = true;
  r.oracles = {{"pipeline.detector", "simulated"}};
  r.vocabulary = LabelVocabulary::coco80;
  tally_frame({detection(0, 0, 100, 45, "couch", 0.6f, 57)}, frame_instances(), LabelVocabulary::coco80, MatchOptions{},
              r.tally);
  r.frames = r.tally.frames;
  const std::string md = perception_markdown({r});
  EXPECT_NE(md.find("(**ORACLE**: reads the instance masks)"), std::string::npos) << md;
  EXPECT_NE(md.find("ORACLE: pipeline.detector (simulated) reads simulator ground truth"), std::string::npos) << md;
  EXPECT_NE(md.find("| wardrobe | 1 | - | not in vocabulary |"), std::string::npos) << md;
  EXPECT_NE(md.find("| sofa | 1 | 1 | 1.00 | 1 | 1 | 1.00 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| **overall** | 2 | 1 | **0.50** | 1 | 1 | **1.00** |"), std::string::npos) << md;
  const std::string csv = perception_csv({r});
  EXPECT_NE(csv.find("ours_greedy,simulated,1,wardrobe,0,1,0,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("ours_greedy,simulated,1,overall,1,2,1,0.5000,1,1,1.0000"), std::string::npos) << csv;
}

TEST(PerceptionReport, TheGoalDescriptionIsJudgedAgainstTheGoalsPixelsInTheGoalImage) {
  // I_g: the goal bookcase (id 7) at the centre, a plant (id 3) in front of it lower left.
  InstanceImage ids(256, 256, -1);
  fill(ids, 7, 100, 120, 156, 200);
  fill(ids, 3, 80, 190, 130, 250);
  const Detection bookcase = detection(101, 119, 157, 201, "bookcase", 0.8f);
  const Detection plant = detection(80, 190, 130, 250, "plant", 0.7f);
  auto judge = [&](const Detection* chosen, const std::vector<Detection>& kept, const std::string& category) {
    GoalDescription g;
    if (chosen) g.has_object = true, g.object = *chosen;
    return judge_goal_description("test_hard_001", 7, category, ids, g, kept, LabelVocabulary::open, 0.5);
  };
  GoalDescriptionRecord r = judge(&bookcase, {bookcase, plant}, "bookcase");
  EXPECT_EQ(r.outcome, GoalOutcome::correct);
  EXPECT_GT(r.iou, 0.9);
  EXPECT_FLOAT_EQ(r.goal_box[0], 100.0f);
  EXPECT_FLOAT_EQ(r.goal_box[3], 200.0f);
  EXPECT_EQ(r.detections, 2);
  Detection cabinet = bookcase;
  cabinet.label = "cabinet";
  EXPECT_EQ(judge(&cabinet, {cabinet, plant}, "bookcase").outcome, GoalOutcome::wrong_label);
  EXPECT_EQ(judge(&plant, {bookcase, plant}, "bookcase").outcome, GoalOutcome::other_detected);
  EXPECT_EQ(judge(&plant, {plant}, "bookcase").outcome, GoalOutcome::other_missed);
  r = judge(nullptr, {plant}, "bookcase");
  EXPECT_EQ(r.outcome, GoalOutcome::none);
  EXPECT_TRUE(r.label.empty());

  PerceptionReport report;
  report.name = "ours_greedy";
  report.detector = "simulated";
  report.goals = {judge(&bookcase, {bookcase}, "bookcase"), judge(&plant, {bookcase, plant}, "bookcase")};
  EXPECT_EQ(report.goal_count(GoalOutcome::correct), 1);
  const std::string md = perception_markdown({report});
  EXPECT_NE(md.find("| 2 | **1 (0.50)** | 0 (0.00) | 1 (0.50) | 0 (0.00) | 0 (0.00) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| test_hard_001 | bookcase | other_object_goal_detected | plant |"), std::string::npos) << md;
  const std::string csv = goal_descriptions_csv({report});
  EXPECT_NE(csv.find("ours_greedy,test_hard_001,bookcase,correct,bookcase,"), std::string::npos) << csv;
}

}  // namespace

// The memory graph's update rules (Eq. 1-2), the robust 3D box of a detection, the goal
// object of I_g, and the JSON the graph is written as.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "qnav/error.hpp"
#include "qnav/memory/memory_graph.hpp"
#include "qnav/memory/object_box.hpp"
#include "qnav/memory/perception.hpp"

using namespace qnav;

namespace {

Pose at(double x, double y, double yaw = 0) { return Pose::from_position_yaw({x, y, 1.0}, yaw); }

ObjectEvidence evidence(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::vector<float> visual, float score,
                        const std::string& label = "chair") {
  ObjectEvidence e;
  e.box = Eigen::AlignedBox3d(lo, hi);
  e.visual = std::move(visual);
  e.detection.score = score;
  e.detection.label = label;
  return e;
}

// A goal object whose look is {1, 0} and whose label embedding is {0, 1}.
GoalDescription goal_object_description() {
  GoalDescription g;
  g.has_object = true;
  g.object_visual = {1, 0};
  g.semantic = {0, 1};
  return g;
}

TEST(MemoryGraph, CosineSimilarity) {
  EXPECT_NEAR(cosine_similarity({1, 0}, {1, 0}), 1.0, 1e-12);
  EXPECT_NEAR(cosine_similarity({1, 0}, {0, 2}), 0.0, 1e-12);
  EXPECT_NEAR(cosine_similarity({1, 1}, {-1, -1}), -1.0, 1e-12);
  EXPECT_EQ(cosine_similarity({}, {1}), 0.0);
  EXPECT_EQ(cosine_similarity({0, 0}, {1, 0}), 0.0);
  EXPECT_THROW(cosine_similarity({1, 0}, {1, 0, 0}), Error);
}

TEST(MemoryGraph, ObservationNodesAreStoredWhenTheViewIsNew) {
  MemoryOptions o;
  o.observation_similarity = 0.9;
  o.observation_radius = 1.5;
  MemoryGraph m(o);
  EXPECT_EQ(m.add_observation({1, 0}, at(0, 0), 0), 0);
  // Similar and near: the same node.
  EXPECT_EQ(m.add_observation({0.99f, 0.05f}, at(0.5, 0), 1), 0);
  // Dissimilar: a new node, linked in time to the current one.
  EXPECT_EQ(m.add_observation({0, 1}, at(0.5, 0), 2), 1);
  // Similar but far: a new node as well (a look-alike wall in another room).
  EXPECT_EQ(m.add_observation({1, 0}, at(5, 0), 3), 2);
  ASSERT_EQ(m.observations().size(), 3u);
  EXPECT_EQ(m.current_observation(), 2);
  const std::vector<std::pair<int, int>> temporal = {{0, 1}, {1, 2}};
  EXPECT_EQ(m.temporal_edges(), temporal);
  EXPECT_EQ(m.observations()[1].step, 2);
}

TEST(MemoryGraph, DetectionsMergeByPlaceAndLookAndKeepTheBestFeatures) {
  MemoryGraph m;
  m.set_goal({{}, true, Detection{}, {0, 1}, {}, {}});
  const int obs = m.add_observation({1, 0}, at(0, 0), 0);
  auto ids = m.add_objects({evidence({2, 0, 0}, {2.5, 0.5, 0.8}, {0.2f, 1.f}, 0.5f)}, obs, 0);
  ASSERT_EQ(ids.size(), 1u);
  // Overlapping, alike, more confident: same node, box grown, features replaced.
  ids = m.add_objects({evidence({2.2, 0.1, 0}, {2.7, 0.6, 0.8}, {0.f, 1.f}, 0.9f, "armchair")}, obs, 1);
  EXPECT_EQ(ids[0], 0);
  // Same place, a different look: a separate node (two objects side by side).
  ids = m.add_objects({evidence({2.2, 0.1, 0}, {2.7, 0.6, 0.8}, {1.f, 0.f}, 0.9f)}, obs, 1);
  EXPECT_EQ(ids[0], 1);
  // Alike but far away: another instance.
  ids = m.add_objects({evidence({6, 0, 0}, {6.5, 0.5, 0.8}, {0.f, 1.f}, 0.4f)}, obs, 2);
  EXPECT_EQ(ids[0], 2);
  ASSERT_EQ(m.objects().size(), 3u);
  const ObjectNode n = m.objects()[0];
  EXPECT_EQ(n.sightings, 2);
  EXPECT_EQ(n.label, "armchair");
  EXPECT_FLOAT_EQ(static_cast<float>(n.confidence), 0.9f);
  EXPECT_NEAR(n.visual_similarity, 1.0, 1e-9);
  EXPECT_NEAR(n.box.max().x(), 2.7, 1e-12);
  EXPECT_NEAR(n.box.min().x(), 2.0, 1e-12);
  // A less confident later sighting does not overwrite the features.
  m.add_objects({evidence({2.0, 0.0, 0}, {2.5, 0.5, 0.8}, {0.1f, 1.f}, 0.3f, "sofa")}, obs, 3);
  EXPECT_EQ(m.objects()[0].label, "armchair");
  EXPECT_EQ(m.objects()[0].sightings, 3);
  // Edges: each object once per observation node, weighted by Euclidean distance.
  ASSERT_EQ(m.object_edges().size(), 3u);
  EXPECT_NEAR(m.object_edges()[0].distance, (n.box.center() - Eigen::Vector3d(0, 0, 1)).norm(), 1e-9);
  const std::vector<int> seen = m.objects_seen_from(obs);
  EXPECT_EQ(seen.size(), 3u);
}

TEST(MemoryGraph, GoalSimilarityCombinesLookAndMeaning) {
  MemoryGraph m;
  GoalDescription g;
  g.has_object = true;
  g.object_visual = {1, 0};
  g.semantic = {0, 1};
  m.set_goal(g);
  const int obs = m.add_observation({}, at(0, 0), 0);
  ObjectEvidence e = evidence({1, 0, 0}, {1.5, 0.5, 0.5}, {1, 0}, 0.9f);
  e.semantic = {1, 0};  // looks like the goal, but another kind of thing
  m.add_objects({e}, obs, 0);
  EXPECT_NEAR(m.objects()[0].visual_similarity, 1.0, 1e-9);
  EXPECT_NEAR(m.objects()[0].semantic_similarity, 0.0, 1e-9);
  EXPECT_NEAR(m.goal_similarity(m.objects()[0]), 0.5, 1e-9);
}


// The goal is recognised by the sighting most like I_g: a confident view from the other side
// replaces the node's features (Eq. 1's rule) but not its best match; with
// recognition_view: kept the kept feature decides.
TEST(MemoryGraph, RecognitionReadsTheBestSightingUnlessAskedForTheKeptOne) {
  for (const bool best_view : {true, false}) {
    MemoryOptions o;
    o.recognise_best_view = best_view;
    MemoryGraph m(o);
    m.set_goal(goal_object_description());
    const int obs = m.add_observation({}, at(0, 0), 0);
    ObjectEvidence like = evidence({1, 0, 0}, {1.5, 0.5, 0.5}, {1, 0.1f}, 0.4f);
    like.semantic = {0, 1};
    m.add_objects({like}, obs, 0);
    ObjectEvidence other_side = evidence({1, 0, 0}, {1.5, 0.5, 0.5}, {1, 1}, 0.9f);
    other_side.semantic = {0, 1};
    ASSERT_EQ(m.add_objects({other_side}, obs, 1)[0], 0);
    const ObjectNode& n = m.objects()[0];
    const double kept = 1 / std::sqrt(2.0), best = 1 / std::sqrt(1.01);
    EXPECT_NEAR(n.visual_similarity, kept, 1e-6);
    EXPECT_NEAR(n.best_visual_similarity, best, 1e-6);
    EXPECT_NEAR(m.goal_similarity(n), 0.5 * (kept + 1), 1e-6) << "the node feature stays the kept one";
    EXPECT_NEAR(m.recognition_visual(n), best_view ? best : kept, 1e-6);
    EXPECT_NEAR(m.recognition_similarity(n), 0.5 * ((best_view ? best : kept) + 1), 1e-6);
  }
}

// A context feature is kContextStrips strips; its similarity is the mean cosine over the
// strips that both have (a strip clipped away is zeros), -1 when they share none.
TEST(MemoryGraph, ContextSimilarityAveragesTheStripsPresentInBoth) {
  const std::vector<float> a = {1, 0, 0, 1, 1, 0, 0, 0}, b = {1, 0, 1, 0, 0, 0, 0, 1};
  EXPECT_NEAR(context_similarity(a, b, 4), 0.5, 1e-9) << "strips 0 (1) and 1 (0) are in both";
  EXPECT_NEAR(context_similarity(a, a, 4), 1.0, 1e-9);
  EXPECT_EQ(context_similarity(a, {0, 0, 0, 0, 0, 0, 1, 0}, 4), -1.0);
  EXPECT_EQ(context_similarity(a, {}, 4), -1.0);
  EXPECT_THROW(context_similarity(a, {1, 0, 0, 1, 1, 0}, 4), Error);
  EXPECT_EQ(context_match(a, b, 4).strips, 2);
  EXPECT_EQ(context_match(a, {0, 0, 0, 0, 0, 0, 1, 0}, 4).strips, 0);
  EXPECT_EQ(context_strips_present(a, 4), 3);
  EXPECT_EQ(context_strips_present({0, 0, 0, 0}, 4), 0);
}

// Each sighting's surroundings are compared with the goal object's in I_g and the node keeps
// the best; a sighting without a context feature changes nothing, and (context_min_strips 1
// here) one with two strips counts.
TEST(MemoryGraph, TheNodeKeepsTheBestContextSimilarityOverItsSightings) {
  MemoryOptions o;
  o.context_min_strips = 1;
  MemoryGraph m(o);
  GoalDescription g = goal_object_description();
  g.object_context = {1, 0, 1, 0, 0, 1, 0, 1};
  m.set_goal(g);
  const int obs = m.add_observation({}, at(0, 0), 0);
  ObjectEvidence e = evidence({1, 0, 0}, {1.5, 0.5, 0.5}, {1, 0}, 0.5f);
  m.add_objects({e}, obs, 0);
  EXPECT_EQ(m.objects()[0].best_context_similarity, -1.0) << "no context feature yet";
  e.context = {0, 1, 0, 1, 1, 0, 1, 0};  // every strip unlike I_g's
  m.add_objects({e}, obs, 1);
  EXPECT_NEAR(m.objects()[0].best_context_similarity, 0.0, 1e-9);
  e.context = {1, 0, 1, 0, 0, 0, 0, 0};  // the two strips it has match
  m.add_objects({e}, obs, 2);
  EXPECT_NEAR(m.objects()[0].best_context_similarity, 1.0, 1e-9);
  e.context = {0, 1, 0, 1, 1, 0, 1, 0};
  m.add_objects({e}, obs, 3);
  EXPECT_NEAR(m.objects()[0].best_context_similarity, 1.0, 1e-9) << "the best sighting is kept";
  ASSERT_EQ(m.objects().size(), 1u);
}

// A sighting counts only with context_min_strips strips in common with I_g's (3 by default):
// a box that fills the frame has one strip left, and a plain floor strip matches any floor.
// I_g's goal with fewer strips than that asks for all of its own.
TEST(MemoryGraph, ASightingWithTooLittleOfTheSurroundingsDoesNotCount) {
  MemoryGraph m;
  GoalDescription g = goal_object_description();
  g.object_context = {1, 0, 1, 0, 0, 1, 0, 1};
  m.set_goal(g);
  EXPECT_TRUE(m.has_context());
  EXPECT_EQ(m.context_strips_required(), 3);
  const int obs = m.add_observation({}, at(0, 0), 0);
  ObjectEvidence e = evidence({1, 0, 0}, {1.5, 0.5, 0.5}, {1, 0}, 0.5f);
  e.context = {1, 0, 1, 0, 0, 0, 0, 0};  // two strips, both like I_g's
  m.add_objects({e}, obs, 0);
  EXPECT_EQ(m.objects()[0].best_context_similarity, -1.0);
  e.context = {1, 0, 0, 1, 0, 1, 0, 0};  // three strips: 1, 0, 1
  m.add_objects({e}, obs, 1);
  EXPECT_NEAR(m.objects()[0].best_context_similarity, 2.0 / 3.0, 1e-9);

  g.object_context = {1, 0, 1, 0, 0, 0, 0, 0};  // I_g's goal fills its frame but for two strips
  MemoryGraph two;
  two.set_goal(g);
  EXPECT_EQ(two.context_strips_required(), 2);
  e.context = {1, 0, 1, 0, 0, 0, 0, 0};
  two.add_objects({e}, two.add_observation({}, at(0, 0), 0), 0);
  EXPECT_NEAR(two.objects()[0].best_context_similarity, 1.0, 1e-9);

  MemoryGraph none;
  none.set_goal(goal_object_description());
  EXPECT_FALSE(none.has_context());
  EXPECT_EQ(none.context_strips_required(), 0);
}

// The strips beside a box: left, right, above, below, `scale` box sides deep, clipped to the
// image; one clipped to under 2 pixels has zero area.
TEST(ContextStrips, FourStripsBesideTheBoxClippedToTheImage) {
  Detection d;
  d.x0 = 100, d.y0 = 50, d.x1 = 140, d.y1 = 255;
  const auto s = context_strips(d, 256, 256, 1.0);
  ASSERT_EQ(s.size(), static_cast<size_t>(kContextStrips));
  EXPECT_FLOAT_EQ(s[0].x0, 60);
  EXPECT_FLOAT_EQ(s[0].x1, 100);
  EXPECT_FLOAT_EQ(s[0].y0, 50);
  EXPECT_FLOAT_EQ(s[0].y1, 255);
  EXPECT_FLOAT_EQ(s[1].x0, 140);
  EXPECT_FLOAT_EQ(s[1].x1, 180);
  EXPECT_FLOAT_EQ(s[2].y0, 0) << "205 px above, clipped at the top";
  EXPECT_FLOAT_EQ(s[2].y1, 50);
  EXPECT_FLOAT_EQ(s[2].x0, 100);
  EXPECT_FLOAT_EQ(s[2].x1, 140);
  EXPECT_FLOAT_EQ(s[3].area(), 0.f) << "1 px below the box: clipped to nothing";
  d.x0 = 0.5f;
  EXPECT_FLOAT_EQ(context_strips(d, 256, 256, 1.0)[0].area(), 0.f);
}

// A single confident confusion (a chair reported once as a sofa) loses the vote to the label
// most sightings gave; with label_fusion: confident the most confident detection's label wins.
TEST(MemoryGraph, TheLabelIsVotedOverSightingsUnlessAskedForTheConfidentOne) {
  for (const bool vote : {true, false}) {
    MemoryOptions o;
    o.vote_labels = vote;
    MemoryGraph m(o);
    m.set_goal(goal_object_description());  // {0, 1}: the goal is a chair
    const int obs = m.add_observation({}, at(0, 0), 0);
    auto sighting = [&](const std::string& label, float score, std::vector<float> semantic, int step) {
      ObjectEvidence e = evidence({1, 0, 0}, {1.5, 0.5, 0.5}, {1, 0}, score, label);
      e.semantic = std::move(semantic);
      return m.add_objects({e}, obs, step)[0];
    };
    EXPECT_EQ(sighting("chair", 0.5f, {0, 1}, 0), 0);
    EXPECT_EQ(sighting("sofa", 0.8f, {1, 0}, 1), 0);
    EXPECT_EQ(sighting("chair", 0.4f, {0, 1}, 2), 0);
    const ObjectNode& n = m.objects()[0];
    ASSERT_EQ(n.label_votes.size(), 2u);
    EXPECT_NEAR(n.label_votes[0].score, 0.9, 1e-6);
    EXPECT_NEAR(n.label_votes[1].score, 0.8, 1e-6);
    EXPECT_EQ(n.label, vote ? "chair" : "sofa");
    EXPECT_NEAR(n.semantic_similarity, vote ? 1.0 : 0.0, 1e-9);
    EXPECT_FLOAT_EQ(static_cast<float>(n.confidence), 0.8f) << "the visual feature keeps the confident detection";
  }
}

// A label the label encoder could not embed (all zeros) is no evidence: the visual
// similarity alone decides, as without a label encoder.
TEST(MemoryGraph, AZeroLabelEmbeddingIsNoEvidence) {
  MemoryGraph m;
  GoalDescription g;
  g.object_visual = {1, 0};
  g.semantic = {0, 0};
  m.set_goal(g);
  const int obs = m.add_observation({}, at(0, 0), 0);
  ObjectEvidence e = evidence({1, 0, 0}, {1.5, 0.5, 0.5}, {1, 0}, 0.9f);
  e.semantic = {1, 0};
  m.add_objects({e}, obs, 0);
  EXPECT_FALSE(m.has_semantic(m.objects()[0]));
  EXPECT_NEAR(m.goal_similarity(m.objects()[0]), 1.0, 1e-9);
}

TEST(MemoryGraph, JsonHoldsNodesEdgesAndTheGoal) {
  MemoryGraph m;
  m.set_goal({{1, 0}, true, Detection{}, {0, 1}, {}, {}});
  const int obs = m.add_observation({1, 0}, at(0, 0), 0);
  m.add_objects({evidence({2, 0, 0}, {2.5, 0.5, 0.8}, {0.f, 1.f}, 0.9f)}, obs, 0);
  std::ostringstream os;
  m.write_json(os);
  const auto j = nlohmann::json::parse(os.str());
  ASSERT_EQ(j.at("objects").size(), 1u);
  EXPECT_EQ(j["objects"][0]["label"], "chair");
  EXPECT_EQ(j["objects"][0]["visual"].size(), 2u);
  EXPECT_NEAR(j["objects"][0]["goal_similarity"].get<double>(), 1.0, 1e-9);
  EXPECT_EQ(j.at("observations").size(), 1u);
  EXPECT_NEAR(j["observations"][0]["goal_similarity"].get<double>(), 1.0, 1e-9);
  EXPECT_EQ(j.at("object_observation_edges").size(), 1u);
  EXPECT_TRUE(j.at("goal").at("has_object").get<bool>());
  std::ostringstream lean;
  m.write_json(lean, false);
  EXPECT_FALSE(nlohmann::json::parse(lean.str())["objects"][0].contains("visual"));
}

TEST(ObjectBox, BackProjectsTheDominantSurfaceAndIgnoresOutliersAndInvalidDepth) {
  CameraModel cam = CameraModel::from_fov(64, 64, 90, 90);
  DepthImage depth(64, 64, 6.0f);  // the wall behind
  Detection d;
  d.x0 = 16, d.y0 = 16, d.x1 = 48, d.y1 = 48;
  d.mask = MaskImage(64, 64, 0);
  for (int v = 16; v < 48; ++v)
    for (int u = 16; u < 48; ++u) {
      *d.mask.at(u, v) = 1;
      *depth.at(u, v) = 2.0f;  // the object, 2 m ahead
    }
  // Stray pixels inside the mask: the wall seen through a gap, NaN and zero readings.
  for (int u = 16; u < 22; ++u) *depth.at(u, 30) = 6.0f;
  *depth.at(30, 20) = std::nanf("");
  *depth.at(31, 20) = 0.0f;
  MemoryOptions o;
  const Pose pose = Pose::from_position_yaw({0, 0, 1}, 0);  // looking along +x
  const ObjectBoxEstimate b = estimate_object_box(d, depth, pose, cam, o);
  ASSERT_TRUE(b.valid);
  EXPECT_NEAR(b.median_depth, 2.0, 1e-6);
  EXPECT_NEAR(b.box.min().x(), 2.0, 1e-6);
  EXPECT_NEAR(b.box.max().x(), 2.0, 1e-6);  // the wall pixels were dropped
  // 32 of 64 pixels at f = 32 px span about +-1 m at 2 m.
  EXPECT_NEAR(b.box.max().y(), 1.0, 0.12);
  EXPECT_NEAR(b.box.min().y(), -1.0, 0.12);
  EXPECT_NEAR(b.box.center().z(), 1.0, 0.1);
  // Too few valid pixels: no box.
  o.min_object_pixels = 5000;
  EXPECT_FALSE(estimate_object_box(d, depth, pose, cam, o).valid);
}

Detection goal_box(float x0, float y0, float x1, float y1) {
  Detection d;
  d.x0 = x0, d.y0 = y0, d.x1 = x1, d.y1 = y1, d.score = 0.5f;
  return d;
}

TEST(GoalObject, TheLargestWhollyVisibleBoxCentredOnTheCentreColumn) {
  const MemoryOptions centred;  // the default rule
  ASSERT_TRUE(centred.goal_object_centred);
  // A nightstand below the image centre with a lamp on it at the centre, a wall shelf cut by
  // the border and a chair off the centre column: the nightstand, the larger of the two
  // centred boxes inside the image.
  std::vector<Detection> ds = {goal_box(110, 90, 146, 140), goal_box(70, 130, 186, 230), goal_box(100, 0, 200, 60),
                               goal_box(0, 100, 90, 250)};
  EXPECT_EQ(goal_object_index(ds, 256, 256, centred), 1);
  // A plant in front of the goal bookcase, larger but off to one side (its centre 0.74 of its
  // half-width from the column, as in test_hard_001's goal image): the bookcase.
  ds = {goal_box(105, 139, 153, 193), goal_box(82, 188, 135, 254)};
  EXPECT_EQ(goal_object_index(ds, 256, 256, centred), 0);
  ds = {goal_box(100, 0, 160, 60), goal_box(0, 100, 90, 250)};
  EXPECT_EQ(goal_object_index(ds, 256, 256, centred), 0);  // only a cut box is centred: taken
  // The goal was missed: an oven far to the left and a dresser that only just spans the
  // column are not the goal, so there is no goal object.
  ds = {goal_box(51, 144, 76, 166), goal_box(118, 77, 250, 219)};
  EXPECT_EQ(goal_object_index(ds, 256, 256, centred), -1);
  MemoryOptions loose = centred;
  loose.goal_centre_tolerance = 0.9;
  EXPECT_EQ(goal_object_index(ds, 256, 256, loose), 1);  // the dresser's centre is 0.85 half-widths off
  EXPECT_EQ(goal_object_index({}, 256, 256, centred), -1);
}

TEST(GoalObject, TheSpanningRuleFallsBackToTheLargestAnywhere) {
  MemoryOptions spanning;
  spanning.goal_object_centred = false;
  std::vector<Detection> ds = {goal_box(110, 90, 146, 140), goal_box(70, 130, 186, 230), goal_box(100, 0, 200, 60),
                               goal_box(0, 100, 90, 250)};
  EXPECT_EQ(goal_object_index(ds, 256, 256, spanning), 1);
  ds = {goal_box(105, 139, 153, 193), goal_box(82, 188, 135, 254)};
  EXPECT_EQ(goal_object_index(ds, 256, 256, spanning), 1);  // the plant: it spans the column and is larger
  ds = {goal_box(100, 0, 200, 60), goal_box(0, 100, 90, 250)};
  EXPECT_EQ(goal_object_index(ds, 256, 256, spanning), 0);  // only a cut box spans the centre column
  ds = {goal_box(0, 0, 20, 20), goal_box(200, 200, 250, 250)};
  EXPECT_EQ(goal_object_index(ds, 256, 256, spanning), 1);  // none spans it: the largest
  EXPECT_EQ(goal_object_index({}, 256, 256, spanning), -1);
}

}  // namespace

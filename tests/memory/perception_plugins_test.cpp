// The semantic-half plugins on hand-made inputs: the simulated detector (an oracle over
// instance masks), the colour-histogram encoders, memory_greedy selection and the goal_object
// stop.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "qnav/config/config.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/memory/perception.hpp"
#include "qnav/pipeline.hpp"
#include "stub_ground_truth.hpp"

using namespace qnav;

namespace {

PluginRegistry& registry() {
  static PluginRegistry reg({QNAV_BUILD_PLUGIN_DIR});
  return reg;
}

struct Inline {
  explicit Inline(const std::string& yaml) : config(Config::parse(yaml, "inline.yaml")) {}
  StageConfig stage(const std::string& path) const { return config.stage(path); }
  Config config;
  Settings settings;
};

// Two chairs and a lamp seen from the origin looking along +x; the goal image shows chair 1.
class PaintedTruth final : public test::StubGroundTruth {
 public:
  PaintedTruth() {
    objects = {{1, "chair", "a", Eigen::AlignedBox3d(Eigen::Vector3d(2, -0.5, 0.5), Eigen::Vector3d(2.5, 0.0, 1.2))},
               {2, "chair", "b", Eigen::AlignedBox3d(Eigen::Vector3d(2, 0.3, 0.5), Eigen::Vector3d(2.5, 0.8, 1.2))},
               {3, "lamp", "c", Eigen::AlignedBox3d(Eigen::Vector3d(6, 2, 1), Eigen::Vector3d(6.1, 2.1, 1.1))}};
    goal = 1;
    min_pixels = 1;
  }
  InstanceImage instance_image(const Pose& pose) const override {
    InstanceImage ids(256, 256, -1);
    const int shift = static_cast<int>(pose.position.y() * 10);
    paint(ids, 1, 40 + shift, 100, 110 + shift, 200);
    paint(ids, 2, 150 + shift, 100, 220 + shift, 200);
    paint(ids, 3, 10, 10, 14, 14);  // 16 pixels: below min_pixels
    return ids;
  }
  InstanceImage goal_instance_image() const override {
    InstanceImage ids(256, 256, -1);
    paint(ids, 1, 78, 60, 178, 200);
    return ids;
  }
  static void paint(InstanceImage& ids, int id, int u0, int v0, int u1, int v1) {
    for (int v = v0; v < v1; ++v)
      for (int u = std::max(0, u0); u < std::min(256, u1); ++u) *ids.at(u, v) = id;
  }
};

std::unique_ptr<Detector> simulated(const PaintedTruth& truth, const std::string& extra = "") {
  static std::vector<std::unique_ptr<Inline>> keep;  // the plugin keeps a pointer to its settings
  keep.push_back(std::make_unique<Inline>("pipeline:\n  detector: {type: simulated, oracle: true" + extra + "}\n"));
  return registry().create<Detector>(keep.back()->stage("pipeline.detector"), keep.back()->settings, &truth);
}

TEST(SimulatedDetector, NoiselessItReportsEveryVisibleInstanceAsADetectorWould) {
  PaintedTruth truth;
  auto det = simulated(truth,
                       ", recall: 1, size_half_pixels: 1, size_slope: 50, occlusion_exponent: 0, confusion: 0, "
                       "box_jitter: 0, false_positives: 0");
  det->reset(7);
  const ImageRGB rgb(256, 256, 0);
  const Pose pose = Pose::from_position_yaw({0, 0, 1}, 0);
  DetectorInput in;
  in.rgb = &rgb;
  in.pose = &pose;
  const auto dets = det->detect(in);
  ASSERT_EQ(dets.size(), 2u);  // the lamp is too small
  EXPECT_EQ(dets[0].label, "chair");
  EXPECT_FLOAT_EQ(dets[0].x0, 40);
  EXPECT_FLOAT_EQ(dets[0].x1, 110);
  EXPECT_FLOAT_EQ(dets[0].y0, 100);
  EXPECT_FLOAT_EQ(dets[0].y1, 200);
  EXPECT_EQ(dets[0].label_id, -1);  // open vocabulary: no class ids, and never an instance id
  int mask = 0;
  for (auto m : dets[0].mask.data) mask += m != 0;
  EXPECT_EQ(mask, 70 * 100);
  in.goal_image = true;
  in.pose = nullptr;
  const auto goal = det->detect(in);
  ASSERT_EQ(goal.size(), 1u);
  EXPECT_FLOAT_EQ(goal[0].x0, 78);
}

TEST(SimulatedDetector, NoiseIsSeededPerEpisodeAndMissesFarObjects) {
  PaintedTruth truth;
  auto a = simulated(truth, ", false_positives: 2");
  auto b = simulated(truth, ", false_positives: 2");
  const ImageRGB rgb(256, 256, 0);
  const Pose pose = Pose::from_position_yaw({0, 0, 1}, 0);
  DetectorInput in;
  in.rgb = &rgb;
  in.pose = &pose;
  auto boxes = [](const std::vector<Detection>& ds) {
    std::vector<std::array<float, 4>> out;
    for (const auto& d : ds) out.push_back({d.x0, d.y0, d.x1, d.y1});
    return out;
  };
  a->reset(11);
  b->reset(11);
  EXPECT_EQ(boxes(a->detect(in)), boxes(b->detect(in)));
  // Far away, nothing is detected (range_zero 9 m by default).
  const Pose far = Pose::from_position_yaw({-20, 0, 1}, 0);
  auto clean = simulated(truth, ", false_positives: 0");
  clean->reset(3);
  in.pose = &far;
  EXPECT_TRUE(clean->detect(in).empty());
  // Without `oracle: true` the registry refuses it.
  Inline undeclared("pipeline:\n  detector: {type: simulated}\n");
  EXPECT_THROW(registry().create<Detector>(undeclared.stage("pipeline.detector"), undeclared.settings, &truth), Error);
}

TEST(HistogramEncoders, SameColoursAreSimilarOthersAreNot) {
  Inline c("pipeline:\n  observation_encoder: {type: color_histogram}\n  object_encoder: {type: color_histogram}\n");
  auto obs = registry().create<ObservationEncoder>(c.stage("pipeline.observation_encoder"), c.settings);
  auto obj = registry().create<ObjectEncoder>(c.stage("pipeline.object_encoder"), c.settings);
  ImageRGB red(64, 64), blue(64, 64), mixed(64, 64);
  for (int v = 0; v < 64; ++v)
    for (int u = 0; u < 64; ++u) {
      const std::uint8_t r[3] = {200, 30, 30}, b[3] = {30, 30, 200};
      std::copy(r, r + 3, red.at(u, v));
      std::copy(b, b + 3, blue.at(u, v));
      std::copy(u < 32 ? r : b, (u < 32 ? r : b) + 3, mixed.at(u, v));
    }
  const auto er = obs->encode(red), eb = obs->encode(blue);
  EXPECT_NEAR(cosine_similarity(er, obs->encode(red)), 1.0, 1e-6);
  EXPECT_LT(cosine_similarity(er, eb), 0.1);
  // An object's feature counts only its mask: the red half of the mixed image looks like red.
  Detection d;
  d.x0 = 0, d.y0 = 0, d.x1 = 64, d.y1 = 64;
  d.mask = MaskImage(64, 64, 0);
  for (int v = 0; v < 64; ++v)
    for (int u = 0; u < 32; ++u) *d.mask.at(u, v) = 1;
  const auto f = obj->encode(mixed, {d, d});
  ASSERT_EQ(f.size(), 2u);
  const auto full_red = obj->encode(red, {d});
  EXPECT_NEAR(cosine_similarity(f[0], full_red[0]), 1.0, 1e-6);
}

// Two identical red objects, one on a blue wall and one on a green wall: their own features are
// the same, their context features tell them apart; strips clipped by the border are zeros.
TEST(HistogramEncoders, ContextFeaturesSeparateIdenticalObjectsInOtherSurroundings) {
  Inline c("pipeline:\n  object_encoder: {type: color_histogram}\n");
  auto obj = registry().create<ObjectEncoder>(c.stage("pipeline.object_encoder"), c.settings);
  ImageRGB img(128, 64);
  for (int v = 0; v < 64; ++v)
    for (int u = 0; u < 128; ++u) {
      const bool object = ((u >= 24 && u < 40) || (u >= 88 && u < 104)) && v >= 16 && v < 48;
      const std::uint8_t red[3] = {200, 30, 30}, blue[3] = {30, 30, 200}, green[3] = {30, 200, 30};
      const std::uint8_t* px = object ? red : (u < 64 ? blue : green);
      std::copy(px, px + 3, img.at(u, v));
    }
  Detection a, b;
  a.x0 = 24, a.x1 = 40, b.x0 = 88, b.x1 = 104;
  a.y0 = b.y0 = 16, a.y1 = b.y1 = 48;
  const auto own = obj->encode(img, {a, b});
  EXPECT_NEAR(cosine_similarity(own[0], own[1]), 1.0, 1e-6);
  const auto ctx = encode_contexts(*obj, img, {a, b}, 1.0);
  ASSERT_EQ(ctx.size(), 2u);
  ASSERT_EQ(ctx[0].size(), own[0].size() * kContextStrips);
  EXPECT_NEAR(context_similarity(ctx[0], ctx[0], kContextStrips), 1.0, 1e-6);
  EXPECT_LT(context_similarity(ctx[0], ctx[1], kContextStrips), 0.2);
  // A box at the left border has no left strip: that block is zeros.
  Detection edge = a;
  edge.x0 = 0, edge.x1 = 16;
  const auto e = encode_contexts(*obj, img, {edge}, 1.0)[0];
  EXPECT_TRUE(std::all_of(e.begin(), e.begin() + static_cast<long>(own[0].size()), [](float x) { return x == 0; }));
  EXPECT_TRUE(std::any_of(e.begin() + static_cast<long>(own[0].size()), e.end(), [](float x) { return x != 0; }));
}

TEST(MemoryGreedy, ObjectsLikeTheGoalPullTheChoice) {
  Inline c("pipeline:\n  selection_policy: {type: memory_greedy, semantic_weight: 2.0}\n");
  auto policy = registry().create<SelectionPolicy>(c.stage("pipeline.selection_policy"), c.settings);
  MemoryGraph m;
  m.set_goal({{}, true, Detection{}, {0, 1}, {}, {}});
  const int near_goal = m.add_observation({}, Pose::from_position_yaw({5, 0, 1}, 0), 0);
  const int elsewhere = m.add_observation({}, Pose::from_position_yaw({-5, 0, 1}, 0), 1);
  ObjectEvidence e;
  e.box = Eigen::AlignedBox3d(Eigen::Vector3d(6, 0, 0), Eigen::Vector3d(6.5, 0.5, 1));
  e.visual = {0, 1};
  e.detection.score = 0.9f;
  m.add_objects({e}, near_goal, 0);
  std::vector<ActionNode> nodes(2);
  nodes[0].viewpoint.score = 10, nodes[0].observation_node = elsewhere;
  nodes[1].viewpoint.score = 8, nodes[1].observation_node = near_goal;
  SelectionInput in;
  in.nodes = &nodes;
  EXPECT_EQ(policy->select(in), 0);  // without the memory: the higher score
  in.memory = &m;
  EXPECT_EQ(policy->select(in), 1);  // the goal-like object's observation node wins
}

TEST(MemoryGreedy, KeepsTheLastChoiceUntilReachedOrClearlyBeaten) {
  Inline c("pipeline:\n  selection_policy: {type: memory_greedy}\n");
  auto policy = registry().create<SelectionPolicy>(c.stage("pipeline.selection_policy"), c.settings);
  std::vector<ActionNode> nodes(3);
  nodes[0].viewpoint.position = {5, 0, 1}, nodes[0].viewpoint.score = 10;
  nodes[1].viewpoint.position = {-5, 0, 1}, nodes[1].viewpoint.score = 9;
  nodes[2].viewpoint.position = {0, 9, 1}, nodes[2].viewpoint.score = 0;  // sets the spread: 10
  SelectionInput in;
  in.nodes = &nodes;
  in.pose = Pose::from_position_yaw({0, 0, 1}, 0);
  EXPECT_EQ(policy->select(in), 0);
  // A leg later the frontier moved a little: the other node leads by less than half a spread.
  nodes[0].viewpoint.position = {5.3, 0.2, 1}, nodes[0].viewpoint.score = 8;
  nodes[1].viewpoint.score = 10;
  in.pose = Pose::from_position_yaw({1.5, 0, 1}, 0);
  EXPECT_EQ(policy->select(in), 0);
  // By more than half a spread: the other node.
  nodes[0].viewpoint.score = 4;
  EXPECT_EQ(policy->select(in), 1);
  nodes[0].viewpoint.score = 8;
  nodes[1].viewpoint.score = 7;
  EXPECT_EQ(policy->select(in), 1);  // and that one is kept now
  nodes[1].viewpoint.score = 10;
  // The kept node is no longer offered near where it was: the choice is free again.
  nodes[1].viewpoint.position = {-2, 4, 1};
  nodes[0].viewpoint.score = 10.2;
  EXPECT_EQ(policy->select(in), 0);
  nodes[0].viewpoint.score = 9;  // kept from here on ...
  EXPECT_EQ(policy->select(in), 0);
  in.pose = Pose::from_position_yaw({5.1, 0.3, 1}, 0);  // ... until it is reached
  EXPECT_EQ(policy->select(in), 1);
  // A shortcut node replaces the kept exploration node at once.
  in.pose = Pose::from_position_yaw({0, 0, 1}, 0);
  EXPECT_EQ(policy->select(in), 1);  // node 1 kept
  nodes[2].kind = ActionNode::Kind::shortcut, nodes[2].cluster = 4;
  EXPECT_EQ(policy->select(in), 2);
  // Without commitment the higher score wins every time.
  Inline free("pipeline:\n  selection_policy: {type: memory_greedy, commit: false}\n");
  auto greedy = registry().create<SelectionPolicy>(free.stage("pipeline.selection_policy"), free.settings);
  nodes[2].kind = ActionNode::Kind::exploration;
  nodes[0].viewpoint.score = 10.2;
  EXPECT_EQ(greedy->select(in), 0);
  nodes[1].viewpoint.score = 10.5;
  EXPECT_EQ(greedy->select(in), 1);
}

TEST(GoalObjectStop, StopsOnlyNearAGoalLikeDetection) {
  Inline c("pipeline:\n  stop_criterion: {type: goal_object}\n");
  auto stop = registry().create<StopCriterion>(c.stage("pipeline.stop_criterion"), c.settings);
  stop->reset(ImageRGB(8, 8));
  MemoryGraph m;
  m.set_goal({{}, true, Detection{}, {0, 1}, {1, 0}, {}});
  Observation obs;
  obs.pose = Pose::from_position_yaw({0, 0, 1}, 0);
  const int o = m.add_observation({}, obs.pose, 0);
  auto add = [&](double x, std::vector<float> visual, std::vector<float> semantic) {
    ObjectEvidence e;
    e.box = Eigen::AlignedBox3d(Eigen::Vector3d(x, -0.2, 0.5), Eigen::Vector3d(x + 0.4, 0.2, 1.0));
    e.visual = std::move(visual);
    e.semantic = std::move(semantic);
    e.detection.score = 0.9f;
    e.detection.x1 = e.detection.y1 = 100;  // 10000 box pixels
    return e;
  };
  FramePerception f;
  const std::vector<ObjectEvidence> ev = {add(1.0, {0, 1}, {0, 1}),   // looks like it, another kind
                                          add(3.0, {0, 1}, {1, 0})};  // the goal, 3 m away
  f.object_nodes = m.add_objects(ev, o, 0);
  for (const auto& e : ev) f.detections.push_back(e.detection);
  StopInput in;
  in.observation = &obs;
  in.memory = &m;
  in.perception = &f;
  EXPECT_FALSE(stop->decide(in).stop);
  obs.pose = Pose::from_position_yaw({2.2, 0, 1}, 0);  // now 0.8 m from the goal's box
  const StopDecision d = stop->decide(in);
  EXPECT_TRUE(d.stop) << d.reason;
  // Without a memory graph the stop cannot work and says what is missing.
  StopInput bare;
  bare.observation = &obs;
  try {
    stop->decide(bare);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pipeline.detector"), std::string::npos) << e.what();
  }
}

// A goal_object stop with `options` appended to its YAML.
std::unique_ptr<StopCriterion> goal_object_stop(const std::string& options) {
  Inline c("pipeline:\n  stop_criterion: {type: goal_object" + options + "}\n");
  return registry().create<StopCriterion>(c.stage("pipeline.stop_criterion"), c.settings);
}

// An object 0.4 m across at x..x+0.4 ahead of a drone at the origin, 10000 box pixels.
ObjectEvidence evidence_at(double x, std::vector<float> visual, std::vector<float> semantic, std::vector<float> context) {
  ObjectEvidence e;
  e.box = Eigen::AlignedBox3d(Eigen::Vector3d(x, -0.2, 0.5), Eigen::Vector3d(x + 0.4, 0.2, 1.0));
  e.visual = std::move(visual);
  e.semantic = std::move(semantic);
  e.context = std::move(context);
  e.detection.score = 0.9f;
  e.detection.x1 = e.detection.y1 = 100;
  return e;
}

// The goal_object stop (with `options` appended to its YAML) on one detection 1 m ahead whose
// object node has `visual`, `semantic` and `context` features; the goal object's are {0, 1},
// {1, 0} and {1, 0, 1, 0, 1, 0, 1, 0}.
StopDecision decide_one_detection(const std::string& options, std::vector<float> visual, std::vector<float> semantic,
                                  std::vector<float> context) {
  auto stop = goal_object_stop(options);
  MemoryGraph m;
  m.set_goal({{}, true, Detection{}, {0, 1}, {1, 0}, {1, 0, 1, 0, 1, 0, 1, 0}});
  Observation obs;
  obs.pose = Pose::from_position_yaw({0, 0, 1}, 0);
  const int o = m.add_observation({}, obs.pose, 0);
  const ObjectEvidence e = evidence_at(0.8, std::move(visual), std::move(semantic), std::move(context));
  FramePerception f;
  f.object_nodes = m.add_objects({e}, o, 0);
  f.detections.push_back(e.detection);
  StopInput in;
  in.observation = &obs;
  in.memory = &m;
  in.perception = &f;
  return stop->decide(in);
}

// The goal's twin (the same look and kind) in other surroundings does not stop the drone; the
// goal in I_g's surroundings does; -1 turns the test off. A node never seen with enough of its
// surroundings (here one strip of I_g's four: a box filling the frame) does not stop it either,
// unless context_required is off (the earlier rule: no evidence either way).
TEST(GoalObjectStop, ATwinInOtherSurroundingsDoesNotStopIt) {
  auto decide = [](double min_context, std::vector<float> context) {
    return decide_one_detection(", min_context_similarity: " + std::to_string(min_context), {0, 1}, {1, 0},
                                std::move(context));
  };
  const std::vector<float> goal_surroundings = {1, 0, 1, 0, 1, 0, 1, 0}, other = {0, 1, 0, 1, 0, 1, 1, 0};
  EXPECT_TRUE(decide(0.77, goal_surroundings).stop);
  const StopDecision twin = decide(0.77, other);  // context similarity 0.25
  EXPECT_FALSE(twin.stop);
  EXPECT_NE(twin.reason.find("context 0.25"), std::string::npos) << twin.reason;
  EXPECT_TRUE(decide(-1.0, other).stop);
  const std::vector<float> floor_only = {0, 0, 0, 0, 0, 0, 1, 0};  // the strip below, like I_g's
  const StopDecision close = decide(0.77, floor_only);
  EXPECT_FALSE(close.stop) << close.reason;
  EXPECT_NE(close.reason.find("context -1"), std::string::npos) << close.reason;
  EXPECT_FALSE(decide(0.77, {}).stop) << "no context feature while I_g has one";
  EXPECT_TRUE(decide_one_detection(", context_required: false", {0, 1}, {1, 0}, {}).stop);
  EXPECT_TRUE(decide_one_detection(", context_required: false", {0, 1}, {1, 0}, floor_only).stop);
}

// A node of a related label (cos 0.8 to the goal's, below min_semantic_similarity) stops the
// drone only with related_semantic_similarity set, a near-identical look and matching surroundings.
TEST(GoalObjectStop, ARelatedLabelNeedsTheLookAndTheSurroundings) {
  auto decide = [](const std::string& options, std::vector<float> visual, std::vector<float> context) {
    return decide_one_detection(options, std::move(visual), {0.8f, 0.6f}, std::move(context)).stop;
  };
  const std::string on = ", related_semantic_similarity: 0.75";
  const std::vector<float> same = {1, 0, 1, 0, 1, 0, 1, 0}, half = {1, 0, 1, 0, 0, 1, 0, 1};
  EXPECT_FALSE(decide("", {0, 1}, same)) << "off by default";
  EXPECT_TRUE(decide(on, {0, 1}, same));
  EXPECT_FALSE(decide(on, {0.3f, 1}, same)) << "visual 0.96 < related_min_visual 0.97";
  EXPECT_FALSE(decide(on, {0, 1}, half)) << "context 0.5 < related_min_context 0.85";
  EXPECT_FALSE(decide(", related_semantic_similarity: 0.85", {0, 1}, same)) << "label similarity 0.8 < 0.85";
}

// The last resort (nothing left to explore): of the nodes of the goal's kind that look like it
// at last_resort_min_visual, one whose surroundings were not ruled out comes first, then the
// best look; off by default, and nothing without a goal object in I_g.
TEST(GoalObjectStop, TheLastResortIsTheMostGoalLikeNodeOfTheGoalsKind) {
  auto resort = [](const std::string& options, bool goal_object) {
    auto stop = goal_object_stop(options);
    MemoryGraph m;
    m.set_goal({{}, goal_object, Detection{}, {0, 1}, {1, 0}, {1, 0, 1, 0, 1, 0, 1, 0}});
    Observation obs;
    obs.pose = Pose::from_position_yaw({0, 0, 1}, 0);
    const int o = m.add_observation({}, obs.pose, 0);
    const auto add = evidence_at;
    const std::vector<float> like = {1, 0, 1, 0, 1, 0, 1, 0}, unlike = {0, 1, 0, 1, 0, 1, 1, 0};
    FramePerception f;
    f.object_nodes = m.add_objects({add(1, {0, 1}, {0, 1}, like),                // 0: another kind
                                    add(4, {0.6f, 0.8f}, {1, 0}, unlike),        // 1: visual 0.8, a twin's surroundings
                                    add(7, {0.7141428f, 0.7f}, {1, 0}, like),    // 2: visual 0.7, I_g's surroundings
                                    add(10, {0.866f, 0.5f}, {1, 0}, like)},      // 3: visual 0.5
                                   o, 0);
    EXPECT_EQ(f.object_nodes.size(), 4u);
    StopInput in;
    in.observation = &obs;
    in.memory = &m;
    in.perception = &f;
    return stop->last_resort(in);
  };
  EXPECT_EQ(resort("", true).object_node, -1) << "off by default";
  const LastResort r = resort(", last_resort: true", true);
  EXPECT_EQ(r.object_node, 2) << r.reason;
  EXPECT_NE(r.reason.find("visual 0.7"), std::string::npos) << r.reason;
  const LastResort twin = resort(", last_resort: true, last_resort_min_visual: 0.75", true);
  EXPECT_EQ(twin.object_node, 1) << twin.reason;
  EXPECT_NE(twin.reason.find("unlike"), std::string::npos) << twin.reason;
  EXPECT_EQ(resort(", last_resort: true, last_resort_min_visual: 0.9", true).object_node, -1);
  EXPECT_EQ(resort(", last_resort: true", false).object_node, -1) << "no goal object in I_g";
  EXPECT_EQ(resort(", last_resort: true", false).observation_node, -1) << "last_resort_view is off";
}

// Without a goal object in I_g, last_resort_view names the view most like I_g.
TEST(GoalObjectStop, WithoutAGoalObjectTheLastResortIsTheViewMostLikeTheGoalImage) {
  auto stop = goal_object_stop(", last_resort: true, last_resort_view: true");
  MemoryGraph m;
  m.set_goal({{1, 0}, false, Detection{}, {}, {}, {}});
  m.add_observation({0, 1}, Pose::from_position_yaw({0, 0, 1}, 0), 0);
  const int like = m.add_observation({0.9f, 0.1f}, Pose::from_position_yaw({5, 0, 1}, 1.0), 1);
  m.add_observation({0.5f, 0.5f}, Pose::from_position_yaw({10, 0, 1}, 0), 2);
  Observation obs;
  obs.pose = Pose::from_position_yaw({10, 0, 1}, 0);
  FramePerception f;
  StopInput in;
  in.observation = &obs;
  in.memory = &m;
  in.perception = &f;
  const LastResort r = stop->last_resort(in);
  EXPECT_EQ(r.object_node, -1);
  EXPECT_EQ(r.observation_node, like) << r.reason;
  EXPECT_NE(r.reason.find("no goal object"), std::string::npos) << r.reason;
}

}  // namespace

// The learned Siamese stop (plugins/siamese_stop): the network's forward on hand-made
// features, its checkpoint (round trip, another shape refused), training on synthetic
// separable features, and the `siamese` plugin deciding on a memory graph the test fills.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "qnav/config/config.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/memory/memory_graph.hpp"
#include "qnav/memory/perception.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/siamese_stop/flight_sampler.hpp"
#include "qnav/siamese_stop/siamese_net.hpp"
#include "qnav/siamese_stop/stop_trainer.hpp"
#include "qnav/stages/stop_criterion.hpp"
#include "memory/loop_doubles.hpp"
#include "test_util.hpp"
#include "stub_ground_truth.hpp"

using namespace qnav;
using namespace qnav::siamese;

namespace {

constexpr int kObs = 8, kObj = 6, kLabel = 4, kSize = 32;

std::vector<float> random_vector(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> v(n);
  for (auto& x : v) x = u(rng);
  return v;
}

std::vector<float> near(const std::vector<float>& v, std::mt19937_64& rng) {
  std::normal_distribution<float> noise(0.0f, 0.03f);
  std::vector<float> out = v;
  for (auto& x : out) x = std::max(0.0f, x + noise(rng));
  return out;
}

// One decision built by hand: a goal description, one observation node and one detected object
// `distance` metres ahead that either is the goal object (`match`: its embeddings are the
// goal's, slightly perturbed) or an unrelated one.
struct HandFrame {
  MemoryGraph memory;
  FramePerception frame;
  Observation observation;
  StopInput input() const {
    StopInput in;
    in.observation = &observation;
    in.memory = &memory;
    in.perception = &frame;
    return in;
  }
};

void fill(HandFrame& h, bool match, std::mt19937_64& rng, int obs_dim = kObs) {
  GoalDescription goal;
  goal.visual = random_vector(rng, obs_dim);
  goal.has_object = true;
  goal.object_visual = random_vector(rng, kObj);
  goal.semantic = random_vector(rng, kLabel);
  h.memory.set_goal(goal);
  const double distance = match ? 0.8 : 2.6;
  h.observation.rgb = ImageRGB(kSize, kSize, 100);
  h.observation.depth = DepthImage(kSize, kSize, static_cast<float>(distance));
  h.observation.pose = Pose::from_position_yaw(Eigen::Vector3d(0, 0, 1), 0.0);
  h.frame.visual = match ? near(goal.visual, rng) : random_vector(rng, obs_dim);
  h.frame.observation_node = h.memory.add_observation(h.frame.visual, h.observation.pose, 0);
  ObjectEvidence e;
  e.detection.label = match ? "chair" : "lamp";
  e.detection.score = match ? 0.9f : 0.6f;
  const int side = match ? 16 : 6;
  e.detection.x0 = e.detection.y0 = 4;
  e.detection.x1 = e.detection.y1 = static_cast<float>(4 + side);
  e.detection.mask = MaskImage(kSize, kSize, 0);
  for (int v = 4; v < 4 + side; ++v)
    for (int u = 4; u < 4 + side; ++u) *e.detection.mask.at(u, v) = 1;
  e.visual = match ? near(goal.object_visual, rng) : random_vector(rng, kObj);
  e.semantic = match ? goal.semantic : random_vector(rng, kLabel);
  e.box = Eigen::AlignedBox3d(Eigen::Vector3d(distance, -0.3, 0.7), Eigen::Vector3d(distance + 0.6, 0.3, 1.3));
  h.frame.detections.push_back(e.detection);
  h.frame.object_nodes = h.memory.add_objects({e}, h.frame.observation_node, 0);
}

// Separable synthetic views through frame_features (exactly what the plugin computes): half
// match, half do not; scenes "train_*" and "held".
PairSet synthetic_pairs(int views, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  PairSet set;
  for (int i = 0; i < views; ++i) {
    HandFrame h;
    const bool match = i % 2 == 0;
    fill(h, match, rng);
    const FrameFeatures f = frame_features(h.memory, h.frame, h.observation, false, -1, 10.0);
    const int g = set.add_goal(f.goal_observation, f.goal_object);
    set.add_view(g, i % 5 == 4 ? "held" : "train_" + std::to_string(i % 3), match ? "near" : "random", match, f,
                 std::vector<bool>(f.candidates.size(), match));
  }
  return set;
}

NetShape small_shape() {
  NetShape s;
  s.inputs.observation = kObs;
  s.inputs.object = kObj;
  s.projection = 8;
  s.hidden = 16;
  return s;
}

FrameFeatures hand_features(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  FrameFeatures f;
  f.sizes = small_shape().inputs;
  f.goal_observation = random_vector(rng, kObs);
  f.observation = random_vector(rng, kObs);
  f.goal_object = random_vector(rng, kObj);
  for (int c = 0; c < 3; ++c) {
    CandidateFeatures cf;
    cf.object = random_vector(rng, kObj);
    cf.scalars = random_vector(rng, kBaseScalars);
    f.candidates.push_back(cf);
  }
  return f;
}

PluginRegistry& product_registry() {
  static PluginRegistry reg({QNAV_BUILD_PLUGIN_DIR});
  return reg;
}

std::unique_ptr<StopCriterion> make_stop(const std::string& checkpoint, double threshold = 0.5, int consecutive = 1) {
  const Config c = Config::parse("s: {type: siamese, checkpoint: '" + checkpoint + "', threshold: " +
                                     std::to_string(threshold) + ", consecutive: " + std::to_string(consecutive) + "}\n",
                                 "inline.yaml");
  return product_registry().create<StopCriterion>(c.stage("s"), Settings{});
}

StopTrainingOptions quick_options(int epochs) {
  StopTrainingOptions o;
  o.epochs = epochs;
  o.seed = 3;
  o.architecture = small_shape();
  o.train.batch_size = 32;
  o.train.learning_rate = 5e-3;
  return o;
}

}  // namespace

TEST(SiameseNet, ForwardGivesOneProbabilityPerCandidate) {
  const SiameseNet net(small_shape(), 1);
  FrameFeatures f = hand_features(7);
  const std::vector<float> p = net.probabilities(f);
  ASSERT_EQ(p.size(), 3u);
  for (float x : p) {
    EXPECT_TRUE(std::isfinite(x));
    EXPECT_GT(x, 0.0f);
    EXPECT_LT(x, 1.0f);
  }
  // Candidates are independent: the same candidate twice gets the same probability.
  f.candidates[2] = f.candidates[0];
  const std::vector<float> q = net.probabilities(f);
  EXPECT_FLOAT_EQ(q[0], q[2]);
  EXPECT_TRUE(net.probabilities(FrameFeatures{}).empty());
}

TEST(SiameseNet, CheckpointRoundTripKeepsShapeAndOutputs) {
  test::TempDir dir;
  const SiameseNet net(small_shape(), 2);
  const auto file = dir.path() / "stop.pt";
  net.save(file);
  const SiameseNet back = SiameseNet::load(file);
  EXPECT_EQ(back.shape().inputs, net.shape().inputs);
  EXPECT_EQ(back.shape().projection, 8);
  EXPECT_EQ(back.shape().hidden, 16);
  const FrameFeatures f = hand_features(9);
  const auto a = net.probabilities(f), b = back.probabilities(f);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_FLOAT_EQ(a[i], b[i]);
}

TEST(SiameseNet, CheckpointOfAnotherShapeIsRefusedNamingFileAndSizes) {
  test::TempDir dir;
  const auto file = dir.path() / "other_encoders.pt";
  SiameseNet(small_shape(), 2).save(file);
  const SiameseNet net = SiameseNet::load(file);
  FeatureSizes found;
  found.observation = 72;
  found.object = kObj;
  try {
    net.check_inputs(found, file.string());
    FAIL() << "a checkpoint for 8-value observation embeddings accepted 72";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(file.string()), std::string::npos) << m;
    EXPECT_NE(m.find("observation embedding 8"), std::string::npos) << m;
    EXPECT_NE(m.find("observation embedding 72"), std::string::npos) << m;
  }
  EXPECT_NO_THROW(net.check_inputs(small_shape().inputs, file.string()));
  // Not a checkpoint at all.
  const auto junk = dir.path() / "junk.pt";
  dir.write("junk.pt", "not a checkpoint");
  try {
    SiameseNet::load(junk);
    FAIL() << "junk loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(junk.string()), std::string::npos) << e.what();
  }
}

// The scalars carry what the memory graph knows of a node over its sightings: a node first
// seen as the goal object's very look, then (with a higher detection score, so its kept
// feature) as something else, still has its best sighting's similarity and surroundings.
TEST(SiameseFeatures, TheMemoryCuesAreTheNodesBestSightingAndSurroundings) {
  std::mt19937_64 rng(3);
  MemoryGraph memory;
  GoalDescription goal;
  goal.visual = random_vector(rng, kObs);
  goal.has_object = true;
  goal.object_visual = random_vector(rng, kObj);
  goal.object_context = random_vector(rng, kObj * kContextStrips);
  memory.set_goal(goal);
  Observation obs;
  obs.rgb = ImageRGB(kSize, kSize, 100);
  obs.depth = DepthImage(kSize, kSize, 1.0f);
  obs.pose = Pose::from_position_yaw(Eigen::Vector3d(0, 0, 1), 0.0);
  auto sighting = [&](const std::vector<float>& visual, const std::vector<float>& context, float score, int step) {
    FramePerception frame;
    frame.visual = random_vector(rng, kObs);
    frame.observation_node = memory.add_observation(frame.visual, obs.pose, step);
    ObjectEvidence e;
    e.detection.label = "chair";
    e.detection.score = score;
    e.detection.x0 = e.detection.y0 = 4;
    e.detection.x1 = e.detection.y1 = 20;
    e.visual = visual;
    e.context = context;
    e.box = Eigen::AlignedBox3d(Eigen::Vector3d(1.0, -0.3, 0.7), Eigen::Vector3d(1.6, 0.3, 1.3));
    frame.detections.push_back(e.detection);
    frame.object_nodes = memory.add_objects({e}, frame.observation_node, step);
    return frame;
  };
  sighting(goal.object_visual, goal.object_context, 0.5f, 0);
  std::vector<float> other = goal.object_visual;  // alike enough to merge (cos >= 0.5), not the goal's look
  other[0] = other[1] = other[2] = 0.0f;
  const FramePerception second = sighting(other, random_vector(rng, kObj * kContextStrips), 0.9f, 1);
  ASSERT_EQ(memory.objects().size(), 1u) << "both sightings are one node";
  const FrameFeatures f = frame_features(memory, second, obs, false, -1, 10.0);
  ASSERT_EQ(f.candidates.size(), 1u);
  const auto& x = f.candidates[0].scalars;
  ASSERT_EQ(static_cast<int>(x.size()), kBaseScalars);
  EXPECT_NEAR(x[kObjectSimilarity], cosine_similarity(goal.object_visual, other), 1e-6);  // the kept feature's
  EXPECT_NEAR(x[kRecognitionSimilarity], 1.0, 1e-6);
  EXPECT_NEAR(x[kContextSimilarity], 1.0, 1e-6);
  EXPECT_LT(x[kObjectSimilarity], 0.9f);
  // A node no sighting of which had surroundings: -1 (no evidence either way).
  MemoryGraph bare;
  GoalDescription g2 = goal;
  g2.object_context.clear();
  bare.set_goal(g2);
  memory = bare;
  const FramePerception third = sighting(goal.object_visual, {}, 0.5f, 2);
  EXPECT_EQ(frame_features(memory, third, obs, false, -1, 10.0).candidates[0].scalars[kContextSimilarity], -1.0f);
}

// A checkpoint of version 1 (7 scalars, before the memory cues; the one committed until stop
// 22, kept here as a fixture) is refused with a message that names the file and says to retrain.
TEST(SiameseNet, AVersionOneCheckpointIsRefusedWithWhatToDo) {
  const std::filesystem::path old = std::filesystem::path(QNAV_TEST_DATA_DIR) / "siamese_stop_v1.pt";
  ASSERT_TRUE(std::filesystem::exists(old)) << old;
  try {
    SiameseNet::load(old);
    FAIL() << "a version-1 checkpoint loaded";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(old.string()), std::string::npos) << m;
    EXPECT_NE(m.find("version 1"), std::string::npos) << m;
    EXPECT_NE(m.find("qnav train-stop"), std::string::npos) << m;
  }
}

TEST(SiameseTraining, SeparableSyntheticFeaturesAreLearned) {
  const PairSet set = synthetic_pairs(200, 11);
  std::ostringstream log;
  const StopTrainingReport one = train_on_pairs(set, {"held"}, quick_options(1), log);
  const StopTrainingReport many = train_on_pairs(set, {"held"}, quick_options(25), log);
  EXPECT_EQ(many.validation_views, 40);
  EXPECT_EQ(many.validation_scenes, std::vector<std::string>{"held"});
  EXPECT_LT(many.final_train_loss, one.final_train_loss);
  EXPECT_LT(many.final_validation_loss, 0.2);
  EXPECT_GE(many.validation.f1(), 0.95) << log.str();
  EXPECT_GE(many.validation.f1(), one.validation.f1());
}

// projection 0: the MLP reads the scalar similarities alone. It learns the synthetic views
// (their similarities and distances separate them), its checkpoint records no projection and
// comes back with the same outputs, and the output folder lists every candidate in pairs.csv.
TEST(SiameseTraining, ScalarsOnlyNetLearnsAndRoundTripsAndListsItsPairs) {
  test::TempDir dir;
  const PairSet set = synthetic_pairs(200, 11);
  StopTrainingOptions o = quick_options(25);
  o.architecture.projection = 0;
  o.out = dir.path();
  std::ostringstream log;
  const StopTrainingReport r = train_on_pairs(set, {"held"}, o, log);
  EXPECT_GE(r.validation.f1(), 0.95) << log.str();
  const SiameseNet back = SiameseNet::load(r.checkpoint);
  EXPECT_EQ(back.shape().projection, 0);
  // The embeddings do not enter: other embeddings with the same scalars give the same p.
  FrameFeatures f = hand_features(9);
  const std::vector<float> p = back.probabilities(f);
  f.goal_observation.assign(f.goal_observation.size(), 0.5f);
  f.candidates[0].object.assign(f.candidates[0].object.size(), -0.5f);
  const std::vector<float> q = back.probabilities(f);
  ASSERT_EQ(p.size(), 3u);
  ASSERT_EQ(q.size(), 3u);
  for (size_t i = 0; i < p.size(); ++i) EXPECT_FLOAT_EQ(p[i], q[i]);
  std::ifstream csv(dir.path() / "pairs.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("candidate,view,scene,kind,held_out,view_label,label,probability,observation_similarity", 0), 0u)
      << header;
  EXPECT_NE(header.find(",context_similarity"), std::string::npos) << header;
  int rows = 0, held = 0;
  while (std::getline(csv, line)) {
    ++rows;
    held += line.find(",held,") != std::string::npos;
  }
  EXPECT_EQ(rows, static_cast<int>(set.candidates.size()));
  EXPECT_EQ(held, 40);
}

// The goal, a 1 m box whose near face is at x = 4; every pose sees 400 of its pixels and every
// pixel of a view is on it: only the distance decides the success test.
class BoxAheadTruth final : public test::StubGroundTruth {
 public:
  BoxAheadTruth() {
    ObjectInstance box;
    box.id = 7;
    box.category = "chair";
    box.box = Eigen::AlignedBox3d(Eigen::Vector3d(4, -0.5, 0.5), Eigen::Vector3d(5, 0.5, 1.5));
    objects.push_back(box);
    goal = 7;
    pixels = 400;
  }
  InstanceImage instance_image(const Pose&) const override { return InstanceImage(8, 8, 7); }
};

// A recorded flight: one "flight" view per decision (the three of the step limit and the
// last look after it), labelled by the success test at the decision's pose (4 m from the goal
// at the start: negative; 1 m after the first flight: positive, its detection on the goal);
// the stop slot holds what it held before.
TEST(SiameseFlights, EveryDecisionIsAViewLabelledAtItsPoseAndTheStopSlotComesBack) {
  Pipeline p;
  p.environment = std::make_unique<test::ScriptedEnvironment>();
  auto nodes = std::make_unique<test::FixedNodes>();
  ActionNode n;
  n.viewpoint.position = {3, 0, 1};
  n.viewpoint.score = 1.0;
  nodes->nodes = {n};
  p.node_generators.emplace_back("fixed", std::move(nodes));
  p.selection_policy = std::make_unique<test::HighestScore>();
  p.trajectory_planner = std::make_unique<test::LinePlanner>();
  auto stop = std::make_unique<test::StopAt>();
  stop->at = 0;  // would end the flight at once; the recorder holds the slot instead
  const StopCriterion* before = stop.get();
  p.stop_criterion = std::move(stop);
  auto detector = std::make_unique<test::FixedDetector>();
  Detection d;
  d.x0 = 2, d.y0 = 2, d.x1 = 6, d.y1 = 6;
  d.label = "chair";
  d.score = 0.9f;
  detector->detections = {d};
  p.detector = std::move(detector);
  p.observation_encoder = std::make_unique<test::ConstantObservationEncoder>();
  p.object_encoder = std::make_unique<test::ConstantObjectEncoder>();
  p.settings.memory.min_object_pixels = 10;
  Episode e;
  e.episode_id = "e0";
  e.scene_id = "s0";
  e.goal_object_id = 7;
  e.start = Pose::from_position_yaw({0, 0, 1}, 0);
  NavigatorOptions nav;
  nav.step_limit = 3;
  const BoxAheadTruth truth;
  PairSet set;
  const FlightSamples s = sample_flight(p, truth, e, ImageRGB(8, 8, 50), nav, false, SamplerOptions{}, set);
  EXPECT_EQ(p.stop_criterion.get(), before);
  EXPECT_EQ(s.termination, Termination::step_limit);
  EXPECT_EQ(s.decisions, 4);
  ASSERT_EQ(s.views, 4);
  EXPECT_EQ(s.positives, 3);
  ASSERT_EQ(set.views.size(), 4u);
  EXPECT_EQ(set.goal_observation.size(), 1u);  // one goal description per flight
  for (size_t v = 0; v < set.views.size(); ++v) {
    EXPECT_EQ(set.views[v].kind, "flight");
    EXPECT_EQ(set.views[v].scene, "s0");
    EXPECT_EQ(set.views[v].label, v > 0) << v;
    ASSERT_EQ(set.views[v].candidate_count, 1) << v;
    const PairSet::Candidate& c = set.candidates[set.views[v].first_candidate];
    EXPECT_EQ(c.label, v > 0) << v;
    EXPECT_FLOAT_EQ(c.scalars[kMedianDepth], 2.0f) << v;  // the frame's own depth under the detection
  }
  // Without a matcher the count cannot be recorded: a clear error, the slot still restored.
  EXPECT_THROW(sample_flight(p, truth, e, ImageRGB(8, 8, 50), nav, true, SamplerOptions{}, set), Error);
  EXPECT_EQ(p.stop_criterion.get(), before);
}

TEST(SiameseTraining, PairCacheRoundTrip) {
  test::TempDir dir;
  const PairSet set = synthetic_pairs(10, 5);
  set.write(dir.path() / "pairs.bin");
  const PairSet back = PairSet::read(dir.path() / "pairs.bin");
  ASSERT_EQ(back.views.size(), set.views.size());
  ASSERT_EQ(back.candidates.size(), set.candidates.size());
  EXPECT_EQ(back.sizes, set.sizes);
  EXPECT_EQ(back.views[4].scene, "held");
  EXPECT_EQ(back.candidates[3].scalars, set.candidates[3].scalars);
  EXPECT_EQ(back.observation[2], set.observation[2]);
}

// A cache whose candidates do not carry the scalars its header promises (here: a header that
// says the matcher count is there, as if edited or written by another build) is refused,
// naming the file, instead of feeding the head misaligned inputs.
TEST(SiameseTraining, PairCacheWhoseCandidatesDoNotFitItsHeaderIsRefused) {
  test::TempDir dir;
  const auto file = dir.path() / "pairs.bin";
  const PairSet set = synthetic_pairs(10, 5);
  ASSERT_FALSE(set.sizes.matcher);
  set.write(file);
  auto set_matcher_field = [&](std::int32_t value) {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(8 + 3 * 4);  // after the magic, the version, the observation and object sizes
    f.write(reinterpret_cast<const char*>(&value), sizeof value);
  };
  set_matcher_field(1);
  try {
    PairSet::read(file);
    FAIL() << "a cache whose candidates lack the matcher count was read";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(file.string()), std::string::npos) << m;
    EXPECT_NE(m.find("candidate 0 has " + std::to_string(kBaseScalars) + " scalar inputs where the cache's layout has " +
                     std::to_string(kBaseScalars + 1)),
              std::string::npos)
        << m;
  }
  set_matcher_field(0);
  EXPECT_EQ(PairSet::read(file).candidates.size(), set.candidates.size());
}

TEST(SiameseStopPlugin, FiresForTheGoalObjectAndNotForADissimilarOne) {
  test::TempDir dir;
  StopTrainingOptions o = quick_options(25);
  o.out = dir.path() / "run";
  std::ostringstream log;
  const StopTrainingReport r = train_on_pairs(synthetic_pairs(200, 21), {"held"}, o, log);
  ASSERT_TRUE(std::filesystem::exists(r.checkpoint));
  EXPECT_TRUE(std::filesystem::exists(o.out / "curves.csv"));
  EXPECT_TRUE(std::filesystem::exists(o.out / "precision_recall.png"));
  auto stop = make_stop(r.checkpoint.string());
  std::mt19937_64 rng(99);
  int fired_match = 0, fired_other = 0;
  for (int k = 0; k < 10; ++k) {
    HandFrame match, other;
    fill(match, true, rng);
    fill(other, false, rng);
    stop->reset(ImageRGB(kSize, kSize, 0));
    const StopDecision a = stop->decide(match.input());
    const StopDecision b = stop->decide(other.input());
    fired_match += a.stop;
    fired_other += b.stop;
    EXPECT_GT(a.confidence, b.confidence) << a.reason << " / " << b.reason;
  }
  EXPECT_EQ(fired_match, 10);
  EXPECT_EQ(fired_other, 0);

  // consecutive: 2 stops at the second passing view in a row on the same node; a view that
  // does not pass starts the count again, and a decision again on the same frame (the loop
  // after a planning failure) is not a second view.
  auto twice = make_stop(r.checkpoint.string(), 0.5, 2);
  HandFrame match, other;
  fill(match, true, rng);
  fill(other, false, rng);
  double clock = 0.0;
  auto view = [&](HandFrame& h) {
    clock += 1.5;
    h.observation.time = clock;
    return h.input();
  };
  twice->reset(ImageRGB(kSize, kSize, 0));
  const StopDecision first = twice->decide(view(match));
  EXPECT_FALSE(first.stop) << first.reason;
  EXPECT_NE(first.reason.find("1 of 2 in a row"), std::string::npos) << first.reason;
  EXPECT_FALSE(twice->decide(match.input()).stop) << "the same frame again is not a second view";
  EXPECT_FALSE(twice->decide(view(other)).stop);
  EXPECT_FALSE(twice->decide(view(match)).stop) << "the streak was broken";
  const StopDecision second = twice->decide(view(match));
  EXPECT_TRUE(second.stop) << second.reason;
  twice->reset(ImageRGB(kSize, kSize, 0));
  EXPECT_FALSE(twice->decide(view(match)).stop) << "reset() starts a new episode's count";
}

TEST(SiameseStopPlugin, ErrorsNameWhatIsMissing) {
  test::TempDir dir;
  const auto file = dir.path() / "small.pt";
  SiameseNet(small_shape(), 4).save(file);
  auto stop = make_stop(file.string());
  // No memory graph: the pipeline has no detector.
  Observation obs;
  obs.rgb = ImageRGB(kSize, kSize, 0);
  try {
    stop->decide(obs);
    FAIL() << "decided without a memory graph";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pipeline.detector"), std::string::npos) << e.what();
  }
  // Features of other sizes than the checkpoint's: the file and both sizes are named.
  std::mt19937_64 rng(1);
  HandFrame h;
  fill(h, true, rng, kObs + 4);
  try {
    stop->decide(h.input());
    FAIL() << "features of 12 values went into a network for 8";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(file.string()), std::string::npos) << m;
    EXPECT_NE(m.find("observation embedding 12"), std::string::npos) << m;
  }
  // A missing checkpoint is a config error naming the key.
  try {
    make_stop((dir.path() / "absent.pt").string());
    FAIL() << "absent checkpoint accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("absent.pt"), std::string::npos) << e.what();
  }
}

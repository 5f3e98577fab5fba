// The learned action-node policy (plugins/gnn_policy): the graph it reads from a memory graph
// the test fills, the network (probabilities, invariance to node order, batches that do not
// leak into each other, gradients reaching every layer, the cross-layer switch), checkpoints
// (round trip; missing files, files that are not checkpoints and graphs of another g^obs
// width refused), the expert's label, GAE, PPO and imitation
// steps on a synthetic decision problem, the score prior (a residual on memory_greedy), and
// the `gnn_pointer` plugin.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>

#include "qnav/config/config.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/gnn_policy/checkpoint_path.hpp"
#include "qnav/gnn_policy/expert.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/gnn_policy/policy_graph.hpp"
#include "qnav/gnn_policy/policy_net.hpp"
#include "qnav/gnn_policy/policy_trainer.hpp"
#include "qnav/gnn_policy/rollout.hpp"
#include "qnav/memory/memory_graph.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/selection_policy.hpp"
#include "test_util.hpp"
#include "stub_ground_truth.hpp"

using namespace qnav;
using namespace qnav::gnn;

namespace {

constexpr int kGoal = 6;

std::vector<float> random_vector(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> v(n);
  for (auto& x : v) x = u(rng);
  return v;
}

// A memory graph with `observations` observation nodes along x, `objects` objects (each seen
// from two observation nodes) and `actions` action nodes linked to observation nodes.
struct HandDecision {
  MemoryGraph memory;
  std::vector<ActionNode> nodes;
  SelectionInput input() const {
    SelectionInput in;
    in.nodes = &nodes;
    in.memory = &memory;
    in.pose = Pose::from_position_yaw(Eigen::Vector3d(1.0, 0.5, 1.2), 0.4);
    in.step = 7;
    in.velocity = Eigen::Vector3d(0.5, 0.1, 0.0);
    return in;
  }
};

std::unique_ptr<HandDecision> hand_decision(std::uint64_t seed, int observations = 5, int objects = 4,
                                            int actions = 6) {
  std::mt19937_64 rng(seed);
  auto d = std::make_unique<HandDecision>();
  MemoryOptions mo;
  mo.observation_similarity = 2.0;  // every frame stores a node
  d->memory = MemoryGraph(mo);
  GoalDescription goal;
  goal.visual = random_vector(rng, kGoal);
  goal.has_object = true;
  goal.object.label = "armchair";
  goal.object.score = 0.8f;
  goal.object_visual = random_vector(rng, 5);
  d->memory.set_goal(goal);
  for (int i = 0; i < observations; ++i)
    d->memory.add_observation(random_vector(rng, kGoal), Pose::from_position_yaw(Eigen::Vector3d(0.8 * i, 0, 1.2), 0.1 * i),
                              i);
  for (int k = 0; k < objects; ++k) {
    ObjectEvidence e;
    e.detection.label = k % 2 ? "armchair" : "lamp";
    e.detection.score = 0.5f + 0.1f * k;
    e.visual = random_vector(rng, 5);
    const Eigen::Vector3d c(1.5 * k, 2.0, 0.5);
    e.box = Eigen::AlignedBox3d(c, c + Eigen::Vector3d(0.4, 0.4, 0.6));
    d->memory.add_objects({e}, k % observations, k);
    d->memory.add_objects({e}, (k + 1) % observations, k);
  }
  for (int i = 0; i < actions; ++i) {
    ActionNode n;
    n.kind = i == actions - 1 ? ActionNode::Kind::shortcut : ActionNode::Kind::exploration;
    n.viewpoint.position = Eigen::Vector3d(3.0 * std::sin(i), 2.0 * std::cos(i), 1.2);
    n.viewpoint.yaw = 0.5 * i;
    n.viewpoint.score = 10.0 + 3.0 * i;
    n.information = 40.0 + 7.0 * i;
    n.path_length = 1.0 + i;
    n.observation_node = i % observations;
    n.edge_weight = 0.5 * i;
    d->nodes.push_back(n);
  }
  return d;
}

NetShape small_shape(bool cross = true) {
  NetShape s;
  s.goal_embedding = kGoal;
  s.hidden = 16;
  s.heads = 4;
  s.layers = 2;
  s.cross_layer = cross;
  return s;
}

// The graph with observation rows, object rows and action rows permuted.
PolicyGraph permuted(const PolicyGraph& g, const std::vector<int>& obs, const std::vector<int>& obj,
                     const std::vector<int>& act) {
  // obs[new] = old; inverse maps old -> new.
  std::vector<int> obs_inv(obs.size()), obj_inv(obj.size());
  for (size_t i = 0; i < obs.size(); ++i) obs_inv[obs[i]] = static_cast<int>(i);
  for (size_t i = 0; i < obj.size(); ++i) obj_inv[obj[i]] = static_cast<int>(i);
  PolicyGraph p = g;
  for (size_t i = 0; i < obs.size(); ++i)
    std::copy_n(g.observation_features.begin() + obs[i] * kObservationFeatures, kObservationFeatures,
                p.observation_features.begin() + i * kObservationFeatures);
  for (size_t i = 0; i < obj.size(); ++i)
    std::copy_n(g.object_features.begin() + obj[i] * kObjectFeatures, kObjectFeatures,
                p.object_features.begin() + i * kObjectFeatures);
  for (size_t i = 0; i < act.size(); ++i) {
    std::copy_n(g.action_features.begin() + act[i] * kActionFeatures, kActionFeatures,
                p.action_features.begin() + i * kActionFeatures);
    const int link = g.action_observation[act[i]];
    p.action_observation[i] = link >= 0 ? obs_inv[link] : -1;
  }
  for (auto& e : p.observation_edges) e.from = obs_inv[e.from], e.to = obs_inv[e.to];
  for (auto& e : p.object_edges) e.from = obj_inv[e.from], e.to = obs_inv[e.to];
  std::reverse(p.observation_edges.begin(), p.observation_edges.end());
  std::reverse(p.object_edges.begin(), p.object_edges.end());
  return p;
}

std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("qnav_gnn_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

PluginRegistry& product_registry() {
  static PluginRegistry reg({QNAV_BUILD_PLUGIN_DIR});
  return reg;
}

std::unique_ptr<SelectionPolicy> make_policy(const std::string& checkpoint) {
  const Config c = Config::parse("s: {type: gnn_pointer, checkpoint: '" + checkpoint + "'}\n", "inline.yaml");
  return product_registry().create<SelectionPolicy>(c.stage("s"), Settings{});
}

NetShape prior_shape() {
  NetShape s = small_shape();
  s.score_prior = true;
  return s;
}

}  // namespace

TEST(PolicyGraph, ReadsTheMemoryGraphAndTheNodes) {
  const auto d = hand_decision(1);
  const PolicyGraph g = build_policy_graph(d->input(), {});
  EXPECT_EQ(g.observations, 5);
  EXPECT_EQ(g.objects, static_cast<int>(d->memory.objects().size()));
  EXPECT_EQ(g.actions, 6);
  EXPECT_EQ(g.observation_features.size(), size_t(5 * kObservationFeatures));
  // Temporal edges in both directions.
  EXPECT_EQ(g.observation_edges.size(), 2 * d->memory.temporal_edges().size());
  EXPECT_EQ(g.object_edges.size(), d->memory.object_edges().size());
  // Column 0: cos(r^obs, g^obs); column 6: is the current node (the last one added).
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(g.observation_features[i * kObservationFeatures],
                cosine_similarity(d->memory.observations()[i].visual, d->memory.goal().visual), 1e-5);
    EXPECT_EQ(g.observation_features[i * kObservationFeatures + 6], i == 4 ? 1.0f : 0.0f);
  }
  // The observation node at (0, 0, 1.2) is behind-right of the drone at (1, 0.5) facing 0.4 rad.
  EXPECT_LT(g.observation_features[1], 0.0f);
  // The last object column says "same label as the goal object".
  for (int k = 0; k < g.objects; ++k)
    EXPECT_EQ(g.object_features[k * kObjectFeatures + 14], d->memory.objects()[k].label == "armchair" ? 1.0f : 0.0f);
  // Action nodes: kind, links, IG relative to the largest (the last exploration node's).
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(g.action_features[i * kActionFeatures], i == 5 ? 1.0f : 0.0f);
    EXPECT_EQ(g.action_observation[i], i % 5);
  }
  EXPECT_FLOAT_EQ(g.action_features[4 * kActionFeatures + 1], 1.0f);
  EXPECT_EQ(g.goal_embedding(), kGoal);
  EXPECT_EQ(g.goal[kGoal], 1.0f);  // the goal object was found
  // A checkpoint for another encoder width is refused by name.
  GraphOptions other;
  other.goal_embedding = kGoal + 1;
  try {
    build_policy_graph(d->input(), other);
    FAIL() << "a goal embedding of another width was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("g^obs has 6 values"), std::string::npos) << e.what();
  }
}

TEST(PolicyGraph, WithoutMemoryHasOnlyActionNodes) {
  const auto d = hand_decision(2);
  SelectionInput in = d->input();
  in.memory = nullptr;
  GraphOptions o;
  o.goal_embedding = kGoal;
  const PolicyGraph g = build_policy_graph(in, o);
  EXPECT_EQ(g.observations, 0);
  EXPECT_EQ(g.objects, 0);
  EXPECT_EQ(g.actions, 6);
  for (int link : g.action_observation) EXPECT_EQ(link, -1);
  const PolicyNet net(small_shape(), 0);
  const PolicyOutput out = net.evaluate(g);
  ASSERT_EQ(out.probabilities.size(), 6u);
  EXPECT_NEAR(std::accumulate(out.probabilities.begin(), out.probabilities.end(), 0.0), 1.0, 1e-5);
}

TEST(PolicyGraph, BinaryRoundTripAndCorruptRecords) {
  const auto d = hand_decision(3);
  const PolicyGraph g = build_policy_graph(d->input(), {});
  std::string bytes;
  write_graph(bytes, g);
  write_graph(bytes, g);
  size_t at = 0;
  const PolicyGraph a = read_graph(bytes, at);
  const PolicyGraph b = read_graph(bytes, at);
  EXPECT_EQ(at, bytes.size());
  EXPECT_EQ(a.action_features, g.action_features);
  EXPECT_EQ(a.prior, g.prior);
  EXPECT_EQ(b.object_edges.size(), g.object_edges.size());
  std::string cut = bytes.substr(0, bytes.size() * 3 / 4);  // the first record whole, the second cut
  at = 0;
  read_graph(cut, at);
  EXPECT_THROW(read_graph(cut, at), Error);
  // A graph without a score prior (built by hand) reads back as no preference.
  PolicyGraph bare = g;
  bare.prior.clear();
  std::string bare_bytes;
  write_graph(bare_bytes, bare);
  at = 0;
  EXPECT_EQ(read_graph(bare_bytes, at).prior, std::vector<float>(g.actions, 0.0f));
  std::string bad = bytes;
  bad[0] ^= 0x55;
  at = 0;
  EXPECT_THROW(read_graph(bad, at), Error);
}

TEST(PolicyNet, GivesADistributionOverTheActionNodes) {
  const auto d = hand_decision(4);
  const PolicyNet net(small_shape(), 0);
  const PolicyOutput out = net.evaluate(build_policy_graph(d->input(), {}));
  ASSERT_EQ(out.probabilities.size(), 6u);
  for (float p : out.probabilities) EXPECT_GT(p, 0.0f);
  EXPECT_NEAR(std::accumulate(out.probabilities.begin(), out.probabilities.end(), 0.0), 1.0, 1e-5);
  EXPECT_TRUE(std::isfinite(out.value));
  EXPECT_THROW(PolicyNet(NetShape{kGoal, 18, 2, 4, 2, true}, 0), Error);  // 18 is not a multiple of 4 heads
}

TEST(PolicyNet, IsInvariantToTheOrderOfNodes) {
  const auto d = hand_decision(5, 6, 5, 7);
  const PolicyGraph g = build_policy_graph(d->input(), {});
  const PolicyNet net(small_shape(), 3);
  const PolicyOutput a = net.evaluate(g);
  std::vector<int> obs(g.observations), obj(g.objects), act(g.actions);
  std::iota(obs.begin(), obs.end(), 0);
  std::iota(obj.begin(), obj.end(), 0);
  std::iota(act.begin(), act.end(), 0);
  std::mt19937 rng(9);
  std::shuffle(obs.begin(), obs.end(), rng);
  std::shuffle(obj.begin(), obj.end(), rng);
  std::shuffle(act.begin(), act.end(), rng);
  const PolicyOutput b = net.evaluate(permuted(g, obs, obj, act));
  for (size_t i = 0; i < act.size(); ++i) EXPECT_NEAR(b.probabilities[i], a.probabilities[act[i]], 1e-5);
  EXPECT_NEAR(a.value, b.value, 1e-4);
}

TEST(PolicyNet, GraphsInOneBatchDoNotSeeEachOther) {
  // The imitation loss of a batch is the mean of its graphs' losses: the stacked node sets,
  // offset edge indices and the per-graph softmax keep the graphs apart.
  PolicyNet net(small_shape(), 1);
  PolicyOptimizer opt(net, 1e-3);
  std::vector<Sample> s(3);
  const int sizes[3][3] = {{5, 4, 6}, {2, 0, 3}, {7, 6, 9}};
  for (int i = 0; i < 3; ++i) {
    const auto d = hand_decision(10 + i, sizes[i][0], sizes[i][1], sizes[i][2]);
    s[i].graph = build_policy_graph(d->input(), {});
    s[i].expert.assign(s[i].graph.actions, 0.0f);
    s[i].expert[i % s[i].graph.actions] = 1.0f;
    s[i].ret = 0.5f * i;
  }
  const Losses all = opt.imitation_loss({&s[0], &s[1], &s[2]}, 1.0);
  double policy = 0.0, value = 0.0;
  for (int i = 0; i < 3; ++i) {
    const Losses one = opt.imitation_loss({&s[i]}, 1.0);
    policy += one.policy / 3.0;
    value += one.value / 3.0;
    // The loss of one graph is -log π(expert's node) of its own evaluation.
    const PolicyOutput out = net.evaluate(s[i].graph);
    EXPECT_NEAR(one.policy, -std::log(out.probabilities[i % s[i].graph.actions]), 1e-4);
  }
  EXPECT_NEAR(all.policy, policy, 1e-4);
  EXPECT_NEAR(all.value, value, 1e-4);
}

TEST(PolicyNet, GradientsReachEveryLayer) {
  PolicyNet net(small_shape(), 2);
  std::vector<Sample> s(2);
  for (int i = 0; i < 2; ++i) {
    const auto d = hand_decision(20 + i);
    s[i].graph = build_policy_graph(d->input(), {});
    s[i].expert.assign(s[i].graph.actions, 0.0f);
    s[i].expert[1 + i] = 1.0f;
    s[i].ret = 1.0f;
  }
  const auto norms = net.gradient_norms({&s[0], &s[1]});
  ASSERT_GT(norms.size(), 20u);
  for (const auto& [name, norm] : norms) EXPECT_GT(norm, 0.0) << name << " gets no gradient";
  for (const char* layer : {"layer0.", "layer1.", "embed_obj", "pointer_key", "value_head", "goal_mlp"})
    EXPECT_TRUE(std::any_of(norms.begin(), norms.end(), [&](const auto& n) { return n.first.rfind(layer, 0) == 0; }))
        << layer;
}

TEST(PolicyNet, CrossLayerPassingCarriesTheObjectLayer) {
  const auto d = hand_decision(30);
  PolicyGraph g = build_policy_graph(d->input(), {});
  PolicyGraph changed = g;
  for (int k = 0; k < changed.objects; ++k) changed.object_features[k * kObjectFeatures] = 0.99f;  // like the goal
  const PolicyNet on(small_shape(true), 4), off(small_shape(false), 4);
  const auto a = on.evaluate(g), b = on.evaluate(changed);
  double moved = 0.0;
  for (size_t i = 0; i < a.probabilities.size(); ++i) moved += std::abs(a.probabilities[i] - b.probabilities[i]);
  EXPECT_GT(moved, 1e-4) << "objects do not reach the action nodes";
  const auto c = off.evaluate(g), e = off.evaluate(changed);
  for (size_t i = 0; i < c.probabilities.size(); ++i) EXPECT_FLOAT_EQ(c.probabilities[i], e.probabilities[i]);
  // Without cross-layer passing the object layer gets no gradient.
  PolicyNet off2(small_shape(false), 4);
  Sample s;
  s.graph = g;
  s.expert.assign(g.actions, 1.0f / g.actions);
  for (const auto& [name, norm] : off2.gradient_norms({&s})) {
    if (name.find("w_cross") != std::string::npos || name.find("w_query") != std::string::npos ||
        name.rfind("embed_obj", 0) == 0) {
      EXPECT_EQ(norm, 0.0) << name;
    }
  }
}

// The score prior (PolicyGraph::prior) is memory_greedy's raw preference as a number: 0 for the
// node the plugin itself picks, below 0 for the rest, and exploration nodes at least 1 below
// while a shortcut node is offered (its shortcut priority).
TEST(PolicyGraph, TheScorePriorIsMemoryGreedysPreference) {
  const Config c = Config::parse("s: {type: memory_greedy, commit: false}\n", "inline.yaml");
  int bonus_decided = 0;  // decisions where the semantic bonus, not S(V_i), made the pick
  for (const bool with_shortcut : {true, false}) {
    for (std::uint64_t seed : {60u, 61u, 62u}) {
      // No objects but one like the goal, seen from observation node 2 only: the action node
      // linked to it (node 2) gets the semantic bonus, and its score is just below the best.
      auto d = hand_decision(seed, 5, 0, 6);
      if (!with_shortcut) d->nodes.pop_back();  // the last node is the shortcut node
      ObjectEvidence like_goal;
      like_goal.detection.label = "armchair";
      like_goal.detection.score = 0.9f;
      like_goal.visual = d->memory.goal().object_visual;
      like_goal.box = Eigen::AlignedBox3d(Eigen::Vector3d(2, 3, 0), Eigen::Vector3d(2.5, 3.5, 0.8));
      d->memory.add_objects({like_goal}, d->memory.observations()[2].id, 5);
      for (size_t i = 0; i < d->nodes.size(); ++i) d->nodes[i].viewpoint.score = 10.0 + 0.3 * ((i * 7 + seed) % 5);
      double top = 0.0;
      for (const auto& n : d->nodes)
        if (n.kind == ActionNode::Kind::exploration) top = std::max(top, n.viewpoint.score);
      d->nodes[2].viewpoint.score = top - 0.1;
      auto greedy = product_registry().create<SelectionPolicy>(c.stage("s"), Settings{});
      const SelectionInput in = d->input();
      const int pick = greedy->select(in);
      const PolicyGraph g = build_policy_graph(in, {});
      ASSERT_EQ(g.prior.size(), d->nodes.size());
      EXPECT_EQ(static_cast<int>(std::max_element(g.prior.begin(), g.prior.end()) - g.prior.begin()), pick)
          << "seed " << seed;
      EXPECT_FLOAT_EQ(g.prior[pick], 0.0f);
      int top_score = -1;
      for (int i = 0; i < static_cast<int>(d->nodes.size()); ++i)
        if (d->nodes[i].kind == d->nodes[pick].kind &&
            (top_score < 0 || d->nodes[i].viewpoint.score > d->nodes[top_score].viewpoint.score))
          top_score = i;
      bonus_decided += top_score != pick;
      for (size_t i = 0; i < g.prior.size(); ++i) {
        EXPECT_LE(g.prior[i], 0.0f);
        EXPECT_GE(g.prior[i], -3.0f);
        if (with_shortcut && d->nodes[i].kind == ActionNode::Kind::exploration) {
          EXPECT_LE(g.prior[i], -1.0f);
        }
      }
    }
  }
  EXPECT_GT(bonus_decided, 0) << "the cases never test the semantic bonus";
  // Asked not to, the graph has no prior (a network that does not read it pays nothing for it).
  GraphOptions without;
  without.score_prior = false;
  EXPECT_TRUE(build_policy_graph(hand_decision(64)->input(), without).prior.empty());
}

// With NetShape::score_prior the logits move by exactly exp(s) times a change of the prior
// (exp(s) = 4 at initialisation); without it the prior is not read. The scale learns, the
// flag survives a checkpoint, a graph without a prior is refused, and a checkpoint from before
// the option (the committed ours.pt) loads without it.
TEST(PolicyNet, TheScorePriorIsAResidualOnTheHandWrittenRule) {
  const auto d = hand_decision(63);
  const PolicyGraph g = build_policy_graph(d->input(), {});
  PolicyGraph lowered = g;
  lowered.prior[2] -= 1.0f;
  const PolicyNet with(prior_shape(), 9), without(small_shape(), 9);
  const auto a = with.evaluate(g).probabilities, b = with.evaluate(lowered).probabilities;
  EXPECT_NEAR(std::log(a[2] / a[0]) - std::log(b[2] / b[0]), 4.0, 1e-3);
  EXPECT_NEAR(std::log(a[3] / a[0]), std::log(b[3] / b[0]), 1e-4);  // other nodes keep their ratios
  const auto c = without.evaluate(g).probabilities, e = without.evaluate(lowered).probabilities;
  for (size_t i = 0; i < c.size(); ++i) EXPECT_FLOAT_EQ(c[i], e[i]);
  EXPECT_NE(describe(with.shape()), describe(without.shape()));

  PolicyNet learner(prior_shape(), 9);
  Sample s;
  s.graph = g;
  s.expert.assign(g.actions, 0.0f);
  s.expert[1] = 1.0f;
  bool scale_learns = false;
  for (const auto& [name, norm] : learner.gradient_norms({&s})) scale_learns |= name == "prior_scale" && norm > 0.0;
  EXPECT_TRUE(scale_learns);

  const auto dir = temp_dir("prior");
  with.save(dir / "p.pt");
  const PolicyNet back = PolicyNet::load(dir / "p.pt");
  EXPECT_TRUE(back.shape().score_prior);
  const auto f = back.evaluate(g).probabilities;
  for (size_t i = 0; i < a.size(); ++i) EXPECT_FLOAT_EQ(a[i], f[i]);
  PolicyGraph bare = g;
  bare.prior.clear();
  try {
    with.evaluate(bare);
    FAIL() << "a graph without the score prior went through a network that reads it";
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("score prior"), std::string::npos) << err.what();
  }
  EXPECT_NO_THROW(without.evaluate(bare));
  EXPECT_FALSE(PolicyNet::load(resolve_checkpoint("ours.pt")).shape().score_prior);
  // The plugin gives a checkpoint that reads the prior its prior.
  auto plugin = make_policy((dir / "p.pt").string());
  EXPECT_EQ(plugin->select(d->input()), static_cast<int>(std::max_element(a.begin(), a.end()) - a.begin()));
}

TEST(PolicyNet, CheckpointRoundTripAndRefusals) {
  const auto dir = temp_dir("checkpoint");
  const auto d = hand_decision(40);
  const PolicyGraph g = build_policy_graph(d->input(), {});
  const PolicyNet net(small_shape(false), 5);
  net.save(dir / "p.pt");
  const PolicyNet back = PolicyNet::load(dir / "p.pt");
  EXPECT_EQ(describe(back.shape()), describe(net.shape()));
  EXPECT_FALSE(back.shape().cross_layer);
  const auto a = net.evaluate(g), b = back.evaluate(g);
  for (size_t i = 0; i < a.probabilities.size(); ++i) EXPECT_FLOAT_EQ(a.probabilities[i], b.probabilities[i]);
  // A missing file, a file that is not a checkpoint.
  EXPECT_THROW(PolicyNet::load(dir / "missing.pt"), Error);
  std::ofstream(dir / "junk.pt") << "not a checkpoint";
  try {
    PolicyNet::load(dir / "junk.pt");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("junk.pt"), std::string::npos);
  }
  // A graph of another goal width cannot go through the network.
  NetShape wide = small_shape();
  wide.goal_embedding = kGoal + 4;
  const PolicyNet other(wide, 0);
  EXPECT_THROW(other.evaluate(g), Error);
}

// The mean of checkpoints' weights: of one net with itself it is that net, it does not depend
// on the order, doubling every input changes nothing, and the mean of two different nets is
// neither of them. Checkpoints of another shape, a missing file and an empty list are refused.
TEST(PolicyNet, AveragingCheckpointsIsTheMeanOfTheirWeights) {
  const auto dir = temp_dir("average");
  const auto d = hand_decision(41);
  const PolicyGraph g = build_policy_graph(d->input(), {});
  PolicyNet(small_shape(), 5).save(dir / "a.pt");
  PolicyNet(small_shape(), 6).save(dir / "b.pt");
  const auto probabilities = [&](const PolicyNet& n) { return n.evaluate(g).probabilities; };
  const auto near = [](const std::vector<float>& x, const std::vector<float>& y, double tol) {
    if (x.size() != y.size()) return false;
    for (size_t i = 0; i < x.size(); ++i)
      if (std::abs(x[i] - y[i]) > tol) return false;
    return true;
  };
  const auto a = probabilities(PolicyNet::load(dir / "a.pt")), b = probabilities(PolicyNet::load(dir / "b.pt"));
  ASSERT_FALSE(near(a, b, 1e-3));
  EXPECT_TRUE(near(probabilities(PolicyNet::average({dir / "a.pt", dir / "a.pt"})), a, 1e-6));
  const auto ab = probabilities(PolicyNet::average({dir / "a.pt", dir / "b.pt"}));
  EXPECT_TRUE(near(probabilities(PolicyNet::average({dir / "b.pt", dir / "a.pt"})), ab, 1e-6));
  EXPECT_TRUE(near(probabilities(PolicyNet::average({dir / "a.pt", dir / "b.pt", dir / "b.pt", dir / "a.pt"})), ab, 1e-6));
  EXPECT_FALSE(near(ab, a, 1e-3));
  EXPECT_FALSE(near(ab, b, 1e-3));
  const PolicyNet mean = PolicyNet::average({dir / "a.pt", dir / "b.pt"});
  EXPECT_EQ(describe(mean.shape()), describe(small_shape()));
  mean.save(dir / "ab.pt");
  EXPECT_TRUE(near(probabilities(PolicyNet::load(dir / "ab.pt")), ab, 1e-7));

  PolicyNet(small_shape(false), 5).save(dir / "fused_off.pt");
  try {
    PolicyNet::average({dir / "a.pt", dir / "fused_off.pt"});
    FAIL() << "checkpoints of two shapes were averaged";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("fused_off.pt"), std::string::npos) << m;
    EXPECT_NE(m.find("cross-layer off"), std::string::npos) << m;
    EXPECT_NE(m.find("cross-layer on"), std::string::npos) << m;
  }
  EXPECT_THROW(PolicyNet::average({dir / "a.pt", dir / "missing.pt"}), Error);
  EXPECT_THROW(PolicyNet::average({}), Error);
}

TEST(Expert, PrefersTheNodeOnTheWayAndSoftensByTemperature) {
  const std::vector<double> costs = {5.0, 3.0, std::numeric_limits<double>::infinity(), 4.0};
  const auto p = expert_distribution(costs, 1.0);
  ASSERT_EQ(p.size(), 4u);
  EXPECT_GT(p[1], p[3]);
  EXPECT_GT(p[3], p[0]);
  EXPECT_EQ(p[2], 0.0f);
  EXPECT_NEAR(p[1] / p[3], std::exp(1.0), 1e-4);
  const auto sharp = expert_distribution(costs, 0.01);
  EXPECT_NEAR(sharp[1], 1.0f, 1e-5);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(expert_distribution({inf, inf}, 1.0).empty());
}

TEST(Rollout, GaeOfAKnownEpisode) {
  std::vector<Sample> s(3);
  s[0].value = 1.0f, s[1].value = 2.0f, s[2].value = 0.5f;
  const std::vector<float> r = {0.0f, 1.0f, 10.0f};
  fill_advantages(s, r, 0.9, 0.8);
  // δ2 = 10 - 0.5; δ1 = 1 + 0.9*0.5 - 2; δ0 = 0 + 0.9*2 - 1.
  const double d2 = 9.5, d1 = 1 + 0.45 - 2, d0 = 1.8 - 1;
  const double a2 = d2, a1 = d1 + 0.72 * a2, a0 = d0 + 0.72 * a1;
  EXPECT_NEAR(s[2].advantage, a2, 1e-5);
  EXPECT_NEAR(s[1].advantage, a1, 1e-5);
  EXPECT_NEAR(s[0].advantage, a0, 1e-5);
  EXPECT_NEAR(s[0].ret, a0 + 1.0, 1e-5);
}

// A goal at `goal`, reached in a straight line from anywhere; the test sets how much of it a
// pose sees.
class PointGoalTruth final : public test::StubGroundTruth {
 public:
  explicit PointGoalTruth(const Eigen::Vector3d& at) : at_(at) {
    ObjectInstance i;
    i.id = 3;
    i.box = Eigen::AlignedBox3d(at - Eigen::Vector3d::Constant(0.1), at + Eigen::Vector3d::Constant(0.1));
    objects.push_back(i);
    goal = 3;
  }
  std::vector<Eigen::Vector3d> optimal_path(const Eigen::Vector3d& from) const override { return {from, at_}; }

 private:
  Eigen::Vector3d at_;
};

// Always the same node; counts what it was asked.
class SameNode final : public SelectionPolicy {
 public:
  void reset() override { ++resets; }
  int select(const SelectionInput&) override {
    ++calls;
    return node;
  }
  int node = 4, calls = 0, resets = 0;
};

// The observable expert labels the explorer's choice (one-hot) until the goal has been in view
// at a decision, then the true-path expert's, also once the goal is out of view again; the
// explorer is reset with the episode and asked at every decision. Without it the true-path
// expert labels from the start.
TEST(Rollout, TheObservableExpertLabelsTheExplorersChoiceUntilTheGoalIsInView) {
  const auto d = hand_decision(3);
  PointGoalTruth truth(d->nodes[2].viewpoint.position);  // node 2 stands on the goal
  SameNode explorer;
  RolloutOptions ro;
  ro.exploration_expert = &explorer;
  const PolicyNet net(small_shape(), 0);
  RolloutPolicy policy(net, truth, ro, 1);
  policy.reset();
  EXPECT_EQ(explorer.resets, 1);
  SelectionInput in = d->input();
  auto label_argmax = [&] {
    const std::vector<float>& e = policy.samples().back().expert;
    EXPECT_NEAR(std::accumulate(e.begin(), e.end(), 0.0), 1.0, 1e-5);
    return static_cast<int>(std::max_element(e.begin(), e.end()) - e.begin());
  };
  policy.select(in);
  EXPECT_EQ(label_argmax(), 4);
  EXPECT_EQ(policy.samples().back().expert[4], 1.0f);  // one-hot
  in.step = 8;
  truth.pixels = 400;
  policy.select(in);
  EXPECT_EQ(label_argmax(), 2);
  EXPECT_LT(policy.samples().back().expert[2], 1.0f);  // the true-path expert's soft label
  in.step = 9;
  truth.pixels = 0;
  policy.select(in);
  EXPECT_EQ(label_argmax(), 2);
  EXPECT_EQ(explorer.calls, 3);
  EXPECT_EQ(policy.samples().size(), 3u);

  RolloutOptions plain;
  RolloutPolicy alone(net, truth, plain, 1);
  alone.reset();
  in.step = 7;
  alone.select(in);
  const std::vector<float>& e = alone.samples().back().expert;
  EXPECT_EQ(std::max_element(e.begin(), e.end()) - e.begin(), 2);
}

// With a label explorer (`--explorer-label raw`), the label before the goal is seen is its
// choice, while a decision the expert controls flies the (committed) explorer's; both are
// asked at every decision and reset with the episode. After the goal is seen the true-path
// expert labels and flies as before.
TEST(Rollout, ARawExplorerLabelsWhileTheCommittedExplorerFliesTheExpertsDecisions) {
  const auto d = hand_decision(3);
  PointGoalTruth truth(d->nodes[2].viewpoint.position);  // node 2 stands on the goal
  SameNode flying, labelling;
  flying.node = 4;
  labelling.node = 1;
  RolloutOptions ro;
  ro.exploration_expert = &flying;
  ro.exploration_label = &labelling;
  ro.beta = 1.0;  // the expert controls every decision
  const PolicyNet net(small_shape(), 0);
  RolloutPolicy policy(net, truth, ro, 1);
  policy.reset();
  EXPECT_EQ(flying.resets, 1);
  EXPECT_EQ(labelling.resets, 1);
  SelectionInput in = d->input();
  EXPECT_EQ(policy.select(in), 4);  // flown: the committed explorer's node
  EXPECT_EQ(policy.samples().back().expert[1], 1.0f);  // labelled: the raw explorer's node
  EXPECT_EQ(policy.samples().back().expert[4], 0.0f);
  EXPECT_EQ(policy.samples().back().action, 4);
  in.step = 8;
  truth.pixels = 400;
  EXPECT_EQ(policy.select(in), 2);  // goal seen: the true-path expert flies and labels
  const std::vector<float>& e = policy.samples().back().expert;
  EXPECT_EQ(std::max_element(e.begin(), e.end()) - e.begin(), 2);
  EXPECT_EQ(flying.calls, 2);
  EXPECT_EQ(labelling.calls, 2);
}

// A synthetic decision problem: the reward of choosing node i is its IG column, so the
// expected reward under π must rise with PPO, and imitation must learn to point at the expert.
TEST(PolicyTraining, PpoRaisesTheExpectedReturnAndImitationFollowsTheExpert) {
  std::vector<Sample> graphs;
  for (int i = 0; i < 12; ++i) {
    const auto d = hand_decision(100 + i, 4, 3, 5);
    std::mt19937 rng(i);
    std::shuffle(d->nodes.begin(), d->nodes.end(), rng);  // the best node is not always at one index
    Sample s;
    s.graph = build_policy_graph(d->input(), {});
    graphs.push_back(std::move(s));
  }
  auto reward = [](const PolicyGraph& g, int a) { return g.action_features[a * kActionFeatures + 1]; };
  auto expected = [&](const PolicyNet& net) {
    double sum = 0.0;
    for (const auto& s : graphs) {
      const auto p = net.evaluate(s.graph).probabilities;
      for (int a = 0; a < s.graph.actions; ++a) sum += p[a] * reward(s.graph, a);
    }
    return sum / graphs.size();
  };
  PolicyNet net(small_shape(), 6);
  PolicyOptimizer opt(net, 3e-3);
  const double before = expected(net);
  std::mt19937_64 rng(1);
  for (int round = 0; round < 15; ++round) {
    std::vector<Sample> batch;
    for (const auto& g : graphs) {
      Sample s = g;
      const auto out = net.evaluate(s.graph);
      std::discrete_distribution<int> pick(out.probabilities.begin(), out.probabilities.end());
      s.action = pick(rng);
      s.log_prob = std::log(out.probabilities[s.action]);
      s.value = out.value;
      s.advantage = reward(s.graph, s.action) - s.value;
      s.ret = reward(s.graph, s.action);
      batch.push_back(std::move(s));
    }
    std::vector<const Sample*> ptrs;
    for (const auto& s : batch) ptrs.push_back(&s);
    for (int e = 0; e < 4; ++e) opt.ppo_step(ptrs, PpoOptions{});
  }
  const double after = expected(net);
  EXPECT_GT(after, before + 0.05) << "PPO did not raise the expected reward (" << before << " -> " << after << ")";

  // Imitation: the expert always points at the node with the smallest D (column 3).
  PolicyNet student(small_shape(), 7);
  PolicyOptimizer sopt(student, 3e-3);
  std::vector<Sample> labelled = graphs;
  std::vector<const Sample*> ptrs;
  for (auto& s : labelled) {
    int best = 0;
    for (int a = 1; a < s.graph.actions; ++a)
      if (s.graph.action_features[a * kActionFeatures + 3] < s.graph.action_features[best * kActionFeatures + 3])
        best = a;
    s.expert.assign(s.graph.actions, 0.0f);
    s.expert[best] = 1.0f;
    s.action = best;
    ptrs.push_back(&s);
  }
  const double first = sopt.imitation_loss(ptrs, 0.0).policy;
  for (int e = 0; e < 150; ++e) sopt.imitation_step(ptrs, 0.0);
  EXPECT_LT(sopt.imitation_loss(ptrs, 0.0).policy, 0.3 * first);
  int agree = 0;
  for (const auto& s : labelled) {
    const auto p = student.evaluate(s.graph).probabilities;
    agree += static_cast<int>(std::max_element(p.begin(), p.end()) - p.begin()) == s.action;
  }
  EXPECT_GE(agree, 11);
}

TEST(PolicyTraining, ValidationScenesAreHeldOutBySeed) {
  const std::vector<std::string> scenes = {"s3", "s1", "s2", "s1", "s4", "s5"};
  const auto a = pick_validation_scenes(scenes, 0.4, 0), b = pick_validation_scenes(scenes, 0.4, 0);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.size(), 2u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_TRUE(pick_validation_scenes({"only"}, 0.5, 0).empty());
}

TEST(GnnPointerPlugin, SelectsTheMostProbableNodeAndRefusesOtherShapes) {
  const auto dir = temp_dir("plugin");
  const auto d = hand_decision(50);
  const PolicyNet net(small_shape(), 8);
  net.save(dir / "p.pt");
  auto policy = make_policy((dir / "p.pt").string());
  const SelectionInput in = d->input();
  const auto p = net.evaluate(build_policy_graph(in, {})).probabilities;
  EXPECT_EQ(policy->select(in), static_cast<int>(std::max_element(p.begin(), p.end()) - p.begin()));
  // No nodes: nothing to select.
  std::vector<ActionNode> none;
  SelectionInput empty = in;
  empty.nodes = &none;
  EXPECT_EQ(policy->select(empty), -1);
  // A checkpoint for another observation encoder: a ConfigError naming the key and widths.
  NetShape wide = small_shape();
  wide.goal_embedding = kGoal + 2;
  PolicyNet(wide, 0).save(dir / "wide.pt");
  auto wrong = make_policy((dir / "wide.pt").string());
  try {
    wrong->select(in);
    FAIL() << "a checkpoint of another g^obs width was used";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("s.checkpoint"), std::string::npos) << m;
    EXPECT_NE(m.find("trained on 8"), std::string::npos) << m;
  }
  // A missing checkpoint fails at construction, naming the key.
  try {
    make_policy((dir / "missing.pt").string());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.pt"), std::string::npos) << e.what();
  }
}

// Benchmarks of the learned action-node policy (paper, "Action Node Selection Policy"):
//   policy/forward   one decision's forward pass (encoder Eq. 6-9, pointer decoder, value
//       head) on a graph of 100 action nodes, 200 observation nodes and 100 object nodes
//       (a temporal chain over the observations, each object seen from 3 of them, every action
//       node linked to one), the paper's sizes (128-d, L = 2, 4 heads) and a 360-d g^obs (the
//       colour-histogram encoder's), on one core (LibTorch's intra-op threads set to 1). The
//       goal is 5 ms; median_ms is a counter.
//   policy/graph     build_policy_graph() on a memory graph of the same size (plain C++);
//       score_prior:1 adds the score prior (memory_greedy's value of every node), which only a
//       network trained with policy.score_prior reads; score_prior:0 is what ours.pt costs.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <random>

#include "qnav/gnn_policy/policy_graph.hpp"
#include "qnav/gnn_policy/policy_net.hpp"
#include "qnav/memory/memory_graph.hpp"

using namespace qnav;

namespace {

constexpr int kActions = 100, kObservations = 200, kObjects = 100, kGoalWidth = 360;

// A memory graph and action nodes of the benchmark's size, drawn with a fixed seed.
struct Decision {
  MemoryGraph memory;
  std::vector<ActionNode> nodes;
  SelectionInput input;
};

std::unique_ptr<Decision> make_decision() {
  auto d = std::make_unique<Decision>();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  MemoryOptions mo;
  mo.observation_similarity = 2.0;  // every frame a new observation node
  d->memory = MemoryGraph(mo);
  GoalDescription goal;
  for (int i = 0; i < kGoalWidth; ++i) goal.visual.push_back(u(rng));
  goal.has_object = true;
  for (int i = 0; i < 32; ++i) goal.object_visual.push_back(u(rng));
  d->memory.set_goal(goal);
  for (int i = 0; i < kObservations; ++i) {
    std::vector<float> v(kGoalWidth);
    for (auto& x : v) x = u(rng);
    d->memory.add_observation(v, Pose::from_position_yaw(Eigen::Vector3d(0.1 * i, 3 * u(rng), 1.2), u(rng) * 6), i);
  }
  // Objects: each added from three observation nodes.
  for (int k = 0; k < kObjects; ++k) {
    ObjectEvidence e;
    e.detection.label = "chair";
    e.detection.score = u(rng);
    for (int i = 0; i < 32; ++i) e.visual.push_back(u(rng));
    const Eigen::Vector3d c(0.2 * k, 4 * u(rng), 0.5);
    e.box = Eigen::AlignedBox3d(c, c + Eigen::Vector3d(0.5, 0.5, 0.8));
    d->memory.add_objects({e}, (k * 2) % kObservations, k);
  }
  for (int i = 0; i < kActions; ++i) {
    ActionNode n;
    n.kind = i < 90 ? ActionNode::Kind::exploration : ActionNode::Kind::shortcut;
    n.viewpoint.position = Eigen::Vector3d(10 * u(rng), 5 * u(rng), 1.2);
    n.viewpoint.yaw = u(rng) * 6;
    n.viewpoint.score = 100 * u(rng);
    n.information = 200 * u(rng);
    n.path_length = 10 * u(rng);
    n.observation_node = static_cast<int>(u(rng) * (kObservations - 1));
    n.edge_weight = 3 * u(rng);
    d->nodes.push_back(n);
  }
  d->input.nodes = &d->nodes;
  d->input.memory = &d->memory;
  d->input.pose = Pose::from_position_yaw(Eigen::Vector3d(5, 2, 1.2), 0.3);
  d->input.step = 60;
  return d;
}

gnn::PolicyGraph full_graph(const Decision& d) {
  gnn::PolicyGraph g = gnn::build_policy_graph(d.input, {});
  // The memory merges nearby objects; the benchmark wants the full counts, so objects that
  // merged are padded back with copies linked to further observation nodes.
  while (g.objects < kObjects) {
    g.object_features.insert(g.object_features.end(), g.object_features.begin(),
                             g.object_features.begin() + gnn::kObjectFeatures);
    g.object_edges.push_back({g.objects, (g.objects * 2) % kObservations, 0.2f});
    ++g.objects;
  }
  return g;
}

void BM_PolicyForward(benchmark::State& state) {
  gnn::set_torch_threads(1);
  const auto d = make_decision();
  const gnn::PolicyGraph g = full_graph(*d);
  gnn::NetShape shape;
  shape.goal_embedding = g.goal_embedding();
  const gnn::PolicyNet net(shape, 0);
  std::vector<double> ms;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const gnn::PolicyOutput out = net.evaluate(g);
    benchmark::DoNotOptimize(out.value);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
  state.counters["median_ms"] = ms[ms.size() / 2];
  state.counters["observation_nodes"] = g.observations;
  state.counters["object_nodes"] = g.objects;
  state.counters["action_nodes"] = g.actions;
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PolicyForward)->Name("policy/forward")->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_PolicyGraph(benchmark::State& state) {
  const auto d = make_decision();
  gnn::GraphOptions options;
  options.score_prior = state.range(0) != 0;
  for (auto _ : state) {
    const gnn::PolicyGraph g = gnn::build_policy_graph(d->input, options);
    benchmark::DoNotOptimize(g.actions);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PolicyGraph)->Name("policy/graph")->ArgName("score_prior")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

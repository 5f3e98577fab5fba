#pragma once
// What the learned action-node policy reads at one decision (paper, "Action Node Selection
// Policy": the observation Ω is the pose x_t with the memory graph built up to t): the
// observation layer, the object layer, the action nodes and their links, as plain arrays the
// network turns into tensors. Plain C++ (no torch), so the trainer can store millions of
// these and tests can build them by hand.
//
// Node features are goal-relative and drone-centric rather than the raw embeddings: cosine
// similarities of r^obs to g^obs and of r^obj / c^obj to r^obj_g / c^obj_g, positions in the
// drone's yaw frame, and each action node's own kind, IG or Cov, D, |Δψ| and A* edge weight.
// Why: the raw embeddings depend on the configured encoders (colour histograms, CenterNet
// RoI features, a user's TorchScript export) and would tie a checkpoint to one encoder while
// it trains on a few thousand decisions; the similarities carry the cue the paper's
// cross-layer passing exists for (objects like the goal, seen from an observation node, pull
// the drone towards the action nodes linked to it). The goal image's own embedding g^obs is
// the one raw vector kept: it is the decoder's f_g. Action nodes carry their own features
// because several nodes share one observation node and Eq. 9 alone could not tell them apart.
#include <cstdint>
#include <string>
#include <vector>

#include "qnav/navigation/semantic_value.hpp"
#include "qnav/stages/selection_policy.hpp"

namespace qnav::gnn {

// Widths of the per-node feature rows (the columns are documented in policy_graph.cpp).
constexpr int kObservationFeatures = 8;
constexpr int kObjectFeatures = 15;
constexpr int kActionFeatures = 12;
constexpr int kStateFeatures = 6;
// f_g: the goal image's embedding g^obs followed by these scalars.
constexpr int kGoalScalars = 3;

// A directed edge with one scalar feature (metres / 5): observation→observation (temporal
// order, both directions; self loops are added by the network) or object→observation (the
// Euclidean distance of the paper's object–observation edges).
struct GraphEdge {
  int from = -1, to = -1;
  float feature = 0.0f;
};

struct PolicyGraph {
  int observations = 0, objects = 0, actions = 0;
  std::vector<float> observation_features;  // observations × kObservationFeatures
  std::vector<float> object_features;       // objects × kObjectFeatures
  std::vector<float> action_features;       // actions × kActionFeatures
  std::vector<int> action_observation;      // per action node: its observation node's row, -1 for none
  std::vector<GraphEdge> observation_edges;  // between observation rows
  std::vector<GraphEdge> object_edges;       // from = object row, to = observation row
  std::vector<float> state;                  // x_t: kStateFeatures
  std::vector<float> goal;                   // f_g: goal_width() = g^obs width + kGoalScalars
  // Per action node: the hand-written rule's preference, memory_greedy's raw choice as a
  // number (qnav/navigation/semantic_value.hpp): (value_i - the best value of its kind) /
  // spread, at least -2, and 1 less for an exploration node while a shortcut node is offered
  // (memory_greedy's shortcut priority). 0 for the node memory_greedy would pick. The network
  // reads it only with NetShape::score_prior (a residual on the hand-written rule).
  std::vector<float> prior;
  int goal_embedding() const { return static_cast<int>(goal.size()) - kGoalScalars; }
};

struct GraphOptions {
  int step_limit = 150;       // decisions per episode: the step feature is step / step_limit
  int goal_embedding = -1;    // g^obs width expected (-1: whatever the memory has; 0: none)
  SemanticValueOptions prior; // the rule behind PolicyGraph::prior (memory_greedy's defaults)
  bool score_prior = true;    // false: PolicyGraph::prior is left empty (a network that does not read it)
};

// Reads one decision. Without a memory graph the observation and object layers are empty and
// every action node's observation link is -1. Throws qnav::Error when the goal embedding's width
// differs from options.goal_embedding (a checkpoint trained for other encoders).
PolicyGraph build_policy_graph(const SelectionInput& input, const GraphOptions& options);

// Binary round trip for the trainer's decision store (little-endian floats and ints).
void write_graph(std::string& out, const PolicyGraph& g);
// Reads one graph at `offset`, advancing it; throws qnav::Error on a truncated or corrupt record.
PolicyGraph read_graph(const std::string& in, size_t& offset);

}  // namespace qnav::gnn

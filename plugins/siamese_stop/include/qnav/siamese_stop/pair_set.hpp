#pragma once
// Labelled views for training and judging the learned stop: each view holds the inputs of one
// decision (FrameFeatures) and whether stopping there would succeed; each candidate (one
// detection of the view) is labelled positive when its mask lies on the goal instance in a
// view that succeeds. The network is trained per candidate and judged per view, with the
// view's probability the maximum over its candidates, as the stop decides. No torch here.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "qnav/siamese_stop/stop_features.hpp"

namespace qnav::siamese {

struct PairSet {
  struct View {
    int goal = -1;       // index into goal_observation / goal_object
    std::string scene;   // scene id: held-out views come from scenes never trained on
    std::string kind;    // how it was sampled: near, far, occluded, same_category, random
    bool label = false;  // stopping here succeeds (GroundTruth success judgement)
    int first_candidate = 0, candidate_count = 0;
  };
  struct Candidate {
    int view = -1;
    bool label = false;
    std::vector<float> object, scalars;
  };
  FeatureSizes sizes;
  std::vector<std::vector<float>> goal_observation, goal_object;  // per goal (episode)
  std::vector<std::vector<float>> observation;                    // per view
  std::vector<View> views;
  std::vector<Candidate> candidates;

  // Adds a goal (g^obs, r^obj_g) and returns its index.
  int add_goal(const std::vector<float>& goal_observation, const std::vector<float>& goal_object);
  // Adds one view with its candidates' labels (one per candidate). Throws qnav::Error when the
  // sizes differ from the first view's (two encoder configurations mixed in one set).
  void add_view(int goal, const std::string& scene, const std::string& kind, bool label, const FrameFeatures& features,
                const std::vector<bool>& candidate_labels);

  // A binary file (the trainer's sample cache). Throws qnav::Error naming the file.
  void write(const std::filesystem::path& file) const;
  static PairSet read(const std::filesystem::path& file);
};

// Indices of the views (and of their candidates) whose scene is / is not in `scenes`.
struct Split {
  std::vector<int> views, candidates;
};
Split split_by_scene(const PairSet& set, const std::vector<std::string>& scenes, bool inside);

struct BinaryMetrics {
  int true_positives = 0, false_positives = 0, false_negatives = 0, true_negatives = 0;
  double precision() const;
  double recall() const;
  double f1() const;
};
// Per-view metrics: a view is predicted positive when its highest candidate probability
// (`candidate_probability`, indexed like PairSet::candidates) reaches `threshold`; a view
// with no candidate is predicted negative.
std::vector<double> view_scores(const PairSet& set, const std::vector<int>& views,
                                const std::vector<float>& candidate_probability);
BinaryMetrics view_metrics(const PairSet& set, const std::vector<int>& views, const std::vector<double>& scores,
                           double threshold);

}  // namespace qnav::siamese

#pragma once
// Labelled views for the learned stop, drawn around each train episode's goal with the
// simulator's ground truth (a trainer may read it; the stop itself never does). Each view is
// rendered with Environment::observe_at and goes through the config's own perception stages
// (qnav::Perception into the episode's MemoryGraph), so its features are what the stop sees at
// run time. Labels come from the benchmark's success test (judge_success): within the success
// distance and at least GroundTruth::min_visible_pixels of the goal in view. No torch here.
#include <cstdint>
#include <random>

#include "qnav/ground_truth.hpp"
#include "qnav/memory/perception.hpp"
#include "qnav/siamese_stop/pair_set.hpp"
#include "qnav/stages/environment.hpp"
#include "qnav/stages/feature_matcher.hpp"
#include "qnav/types/episode.hpp"

namespace qnav::siamese {

struct SamplerOptions {
  // Views per episode, by kind.
  int near = 10;           // within the success distance, facing the goal (mostly positives)
  int far = 4;             // facing the goal from far_min..far_max of its box (too far)
  int occluded = 3;        // near the goal, facing it, with fewer than min_visible_pixels seen
  int same_category = 5;   // facing another instance of the goal's category (hard negatives)
  int random = 4;          // anywhere in the scene, any yaw
  double far_min = 1.5, far_max = 3.0;  // metres from the goal's box
  double yaw_jitter_deg = 20.0;         // std of the yaw around "facing the object"
  double min_height = 0.5, max_height = 2.0;  // camera above the floor, metres
  double clearance = 0.25;              // from any surface, metres (the body must fit)
  double success_distance = 1.5;
  double max_depth = 10.0;              // camera range, for a mask without depth
  int attempts = 40;                    // poses tried per view before giving up
};

struct EpisodeSamples {
  int views = 0, positives = 0;
  // False when the detector found no goal object in I_g: the stop never fires then (it has
  // nothing to compare), so the episode gives no views.
  bool goal_object = true;
};

// Adds the views of one episode to `set`. `environment` must have been reset to `episode`
// (its ground truth is `truth`); `perception` is reset here with `goal_image`. `matcher` (may be
// null) counts correspondences between I_g and each view when set.sizes.matcher is wanted
// (`use_matcher`). Every random draw comes from `rng`.
EpisodeSamples sample_episode(Environment& environment, const GroundTruth& truth, Perception& perception,
                              const MemoryGraph& memory, const Episode& episode, const ImageRGB& goal_image,
                              FeatureMatcher* matcher, bool use_matcher, const SamplerOptions& options,
                              std::mt19937_64& rng, PairSet& set);

}  // namespace qnav::siamese

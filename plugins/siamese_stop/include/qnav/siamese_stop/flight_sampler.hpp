#pragma once
// Labelled views from the navigation loop's own flights: the config's pipeline flies a train
// episode with a recorder in the stop slot that never stops, and every decision's frame (the
// one the stop would judge) becomes a view, labelled with the benchmark's success test. Views
// sampled around the goal (pair_sampler.hpp) hold few of the frames a flight shows the stop,
// and one false positive in the hundred decisions of a flight ends the episode
// (docs/learned_stop.md, "In the loop"); these views are the flight's own. The trainer reads
// ground truth for the labels; the flight does not (navigate() never sees it). No torch here.
#include "qnav/ground_truth.hpp"
#include "qnav/navigation/navigator.hpp"
#include "qnav/pipeline.hpp"
#include "qnav/siamese_stop/pair_sampler.hpp"
#include "qnav/siamese_stop/pair_set.hpp"

namespace qnav::siamese {

struct FlightSamples : EpisodeSamples {
  Termination termination = Termination::step_limit;  // how the flight ended (never `stopped`)
  int decisions = 0;
};

// Flies `episode` with `pipeline` (whose stop_criterion slot is replaced for the flight and
// restored after) under `navigation`, and adds one view of kind "flight" per decision to `set`.
// `pipeline.feature_matcher` counts correspondences when `use_matcher`. The episode gives no
// views when the detector finds no goal object in I_g (as in sample_episode).
FlightSamples sample_flight(Pipeline& pipeline, const GroundTruth& truth, const Episode& episode,
                            const ImageRGB& goal_image, const NavigatorOptions& navigation, bool use_matcher,
                            const SamplerOptions& options, PairSet& set);

}  // namespace qnav::siamese

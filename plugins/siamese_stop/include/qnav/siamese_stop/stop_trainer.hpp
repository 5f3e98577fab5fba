#pragma once
// `qnav train-stop`: labelled views from the train split's episodes (pair_sampler.hpp), a
// held-out part of the train scenes for validation, Adam + binary cross-entropy for a fixed
// number of epochs, and an output folder that a killed run resumes from:
//   pairs.bin            the sampled features (the sample cache; a rerun does not re-render)
//   pairs_done.txt       episodes whose views are in pairs.bin ("flight:<id>" for a flight's)
//   flights.txt          the budgets the cached flights were flown with (a rerun must match)
//   last.pt, last_adam.pt, last_epoch.txt   the state after the last finished epoch
//   curves.csv           epoch, train loss, held-out loss, held-out precision / recall / F1
//   precision_recall.png held-out precision against recall over thresholds, the chosen one marked
//   siamese_stop.pt      the final checkpoint; summary.md the data, timings and held-out scores
//   pairs.csv            one row per candidate: its view (scene, kind, label), its label, whether it
//                        was held out, the final network's probability and the scalar inputs
// No torch here (siamese_net.hpp keeps it).
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "qnav/episode_io.hpp"
#include "qnav/pipeline.hpp"
#include "qnav/navigation/navigator.hpp"
#include "qnav/siamese_stop/pair_sampler.hpp"
#include "qnav/siamese_stop/siamese_net.hpp"

namespace qnav::siamese {

struct StopTrainingOptions {
  std::filesystem::path out;      // the output folder
  int max_scenes = 40;            // train scenes used (the first ones by id)
  int episodes_per_scene = 3;
  double validation_fraction = 0.2;  // of those scenes, held out (drawn with `seed`)
  int epochs = 60;
  double threshold = 0.5;         // the stop's threshold the metrics are reported at
  bool use_matcher = false;       // the matcher count (pipeline.feature_matcher) is an input
  bool resume = true;             // read the folder's pair cache back (and sample only what is missing)
  bool resume_epochs = true;      // continue from the folder's last epoch
  std::uint64_t seed = 0;
  SamplerOptions sampler;
  // Where views come from: around each goal (pair_sampler.hpp), along the config's own flights
  // of each episode (flight_sampler.hpp), or both. Flights use `flight` as their budgets.
  bool around_goal = true, flights = false;
  NavigatorOptions flight;
  NetShape architecture;          // its inputs are taken from the sampled features
  TrainOptions train;
};

struct StopTrainingReport {
  std::vector<std::string> train_scenes, validation_scenes;
  int train_views = 0, train_positive_views = 0, validation_views = 0, validation_positive_views = 0;
  int train_candidates = 0, validation_candidates = 0;
  double final_train_loss = 0.0, final_validation_loss = 0.0;
  BinaryMetrics validation;  // per view, at options.threshold
  std::vector<std::pair<std::string, BinaryMetrics>> validation_by_kind;  // the same per view kind
  // Per pair (the goal description and one detection, the classifier's own input), at
  // options.threshold: what the network gets right of what the detector gave it.
  BinaryMetrics validation_pairs;
  // Held-out positive views with at least one positive candidate (a detection on the goal):
  // a stop that reads detections recalls at most these.
  int validation_recognisable_views = 0;
  double sampling_seconds = 0.0, training_seconds = 0.0;  // this run's (a resumed part is not counted)
  int epochs_resumed = 0;
  std::filesystem::path checkpoint;
};

// Samples (or reads back) the pairs of `dataset`'s episodes with the pipeline's perception
// stages and environment (which must offer ground truth and observe_at), then trains and
// writes the output folder. Progress goes to `log`.
StopTrainingReport train_stop(Pipeline& pipeline, const Dataset& dataset, const std::filesystem::path& dataset_dir,
                              const StopTrainingOptions& options, std::ostream& log);

// The training half alone, on a pair set in memory (tests use it on synthetic features):
// trains a fresh network on the candidates of `train_views`' scenes and fills the metrics
// on the rest. Writes the folder's curves and checkpoints when options.out is set.
StopTrainingReport train_on_pairs(const PairSet& set, const std::vector<std::string>& validation_scenes,
                                  const StopTrainingOptions& options, std::ostream& log);

// How the `qnav` command reaches train_stop: it opens libqnav_siamese with dlopen only for
// `qnav train-stop`, so every other command starts without loading LibTorch (about a second).
struct TrainerEntry {
  StopTrainingReport (*train_stop)(Pipeline&, const Dataset&, const std::filesystem::path&,
                                   const StopTrainingOptions&, std::ostream&) = nullptr;
};
constexpr const char* kTrainerLibrary = "libqnav_siamese.so";
constexpr const char* kTrainerEntrySymbol = "qnav_siamese_trainer_entry";

}  // namespace qnav::siamese

extern "C" const qnav::siamese::TrainerEntry* qnav_siamese_trainer_entry();

#pragma once
// The exploration benchmark: from the first test episode's start of every scene (the first
// explore.starts_per_scene starts with more), the pipeline
// flies with no goal (no stop criterion needed) until explore.max_path_length metres are
// flown, and the explored fraction of the scene's reachable free space (ground truth, read
// here by the benchmark only) is recorded against the distance flown. Curves are compared by
// their normalised area under the curve:
//   AUC = (1 / D) ∫_0^D f(d) dd,  f the mean explored fraction, a run that ended early keeping
// its last value (it explores nothing more).
#include <cstdint>
#include <string>
#include <vector>

#include "qnav/episode_io.hpp"
#include "qnav/evaluation/metrics.hpp"
#include "qnav/pipeline.hpp"
#include "qnav/types/image.hpp"

namespace qnav {

struct ExplorationCurve {
  std::string scene_id;
  std::string episode_id;                         // the episode whose start the run flew from
  std::vector<std::pair<double, double>> points;  // (metres flown, explored fraction), per frame
  std::string termination;                        // why the run ended
  size_t explorable_voxels = 0;
  double wall_seconds = 0.0;
  double flight_time = 0.0;  // seconds in the air when the run ended (turns in place included)
  // With ExplorationOptions::pictures: the plan with the flown path and the free space the map
  // never observed (draw_exploration_picture); empty otherwise.
  ImageRGB picture;
};

struct ExplorationOptions {
  double max_path_length = 40.0;
  int max_decisions = 300;
  int max_scenes = 0;  // 0 = every scene of the dataset
  int starts_per_scene = 1;  // the first this many episodes of each scene give a start each
  bool progress = true;
  bool pictures = false;  // fill ExplorationCurve::picture
};

std::vector<ExplorationCurve> run_exploration(Pipeline& pipeline, const Dataset& dataset, const ExplorationOptions& options);

// The explored fraction at `distance` (the last point at or before it).
double fraction_at(const ExplorationCurve& curve, double distance);
// The mean over curves every `step` metres from 0 to `max_distance`.
std::vector<double> mean_curve(const std::vector<ExplorationCurve>& curves, double max_distance, double step);
// Normalised area under a curve sampled every `step` metres (trapezoids), in [0, 1].
double area_under_curve(const std::vector<double>& mean, double step);

// One run's AUC over [0, max_distance], sampled every `step` m as mean_curve does. The AUC of
// the mean curve is the mean of these (both are linear in the curves).
double run_area(const ExplorationCurve& curve, double max_distance, double step);

// A percentile-bootstrap 95% interval of the AUC with scenes resampled, the runs of a scene
// kept together (starts in one scene share its layout and are not independent samples).
// `value` is the AUC itself (the mean over every run).
struct AreaInterval {
  double value = 0.0;
  Interval ci;  // {0, 0} without resamples
  int scenes = 0;
};
AreaInterval scene_bootstrap_area(const std::vector<ExplorationCurve>& runs, double max_distance, double step,
                                  int resamples, std::uint64_t seed);
// The same for the difference a − b of two configs flown from the same starts: per scene the
// mean AUC of a's runs minus b's, averaged over the scenes both have; `better` / `worse`
// count the scenes where a's mean is above / below b's.
struct PairedAreaInterval : AreaInterval {
  int better = 0, worse = 0;
};
PairedAreaInterval paired_scene_bootstrap_area(const std::vector<ExplorationCurve>& a,
                                               const std::vector<ExplorationCurve>& b, double max_distance,
                                               double step, int resamples, std::uint64_t seed);

struct LabelledCurves {
  std::string label;
  std::vector<ExplorationCurve> curves;
};
// Explored fraction against distance: each method's mean (thick) over its scenes (thin).
ImageRGB plot_exploration(const std::vector<LabelledCurves>& methods, double max_distance);

}  // namespace qnav

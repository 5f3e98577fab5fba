#pragma once
// The exploration benchmark: from the first test episode's start of every scene, the pipeline
// flies with no goal (no stop criterion needed) until explore.max_path_length metres are
// flown, and the explored fraction of the scene's reachable free space (ground truth, read
// here by the benchmark only) is recorded against the distance flown. Curves are compared by
// their normalised area under the curve:
//   AUC = (1 / D) ∫_0^D f(d) dd,  f the mean explored fraction, a run that ended early keeping
// its last value (it explores nothing more).
#include <string>
#include <vector>

#include "qnav/episode_io.hpp"
#include "qnav/pipeline.hpp"
#include "qnav/types/image.hpp"

namespace qnav {

struct ExplorationCurve {
  std::string scene_id;
  std::vector<std::pair<double, double>> points;  // (metres flown, explored fraction), per frame
  std::string termination;                        // why the run ended
  size_t explorable_voxels = 0;
  double wall_seconds = 0.0;
  // With ExplorationOptions::pictures: the plan with the flown path and the free space the map
  // never observed (draw_exploration_picture); empty otherwise.
  ImageRGB picture;
};

struct ExplorationOptions {
  double max_path_length = 40.0;
  int max_decisions = 300;
  int max_scenes = 0;  // 0 = every scene of the dataset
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

struct LabelledCurves {
  std::string label;
  std::vector<ExplorationCurve> curves;
};
// Explored fraction against distance: each method's mean (thick) over its scenes (thin).
ImageRGB plot_exploration(const std::vector<LabelledCurves>& methods, double max_distance);

}  // namespace qnav

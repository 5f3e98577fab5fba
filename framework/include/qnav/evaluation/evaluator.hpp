#pragma once
// The evaluator: runs the navigation loop on every episode of a dataset, judges success with
// the environment's ground truth (paper, "Evaluation Metrics": within task.success_distance of
// the goal instance, the instance visible in the current observation, and stopped; see
// success.hpp), and keeps a results folder that a rerun on the same config and dataset resumes.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "qnav/episode_io.hpp"
#include "qnav/evaluation/metrics.hpp"
#include "qnav/evaluation/results_folder.hpp"
#include "qnav/navigation/navigator.hpp"

namespace qnav {

struct EvaluationOptions {
  std::filesystem::path dataset_dir;  // holds episodes.json and goal_images/
  std::filesystem::path out_dir;
  int max_episodes = 0;               // 0 = all
  std::vector<Difficulty> difficulties{Difficulty::easy, Difficulty::medium, Difficulty::hard};
  bool pictures = true;
  // The occupancy map with the action nodes: "episode" (the last decision, beside the top-down
  // picture), "decisions" (also pictures/<episode>/decision_NNN.png) or "none".
  std::string map_pictures = "episode";
  bool progress = true;
  std::string title = "qnav evaluation";
};

struct EvaluationReport {
  Summary summary;
  int episodes = 0;  // in the evaluated set
  int run = 0;       // run now
  int resumed = 0;   // already finished in the results folder
  int errors = 0;    // episodes ended by a plugin exception
};

// Judges one finished navigation with ground truth and fills the record.
EpisodeRecord judge_episode(const Episode& episode, const NavigationOutcome& outcome, const GroundTruth& truth,
                            double success_distance);

// The configured stages whose plugin type reads ground truth (PluginInfo::oracle), in pipeline
// order: what every summary of the pipeline's records names.
std::vector<OracleStage> oracle_stages(const std::vector<PipelineEntry>& entries);

// Writes summary.md and summary.json naming the pipeline's oracle stages.
EvaluationReport evaluate(Pipeline& pipeline, const std::string& config_yaml, const Dataset& dataset,
                          const EvaluationOptions& options);

}  // namespace qnav

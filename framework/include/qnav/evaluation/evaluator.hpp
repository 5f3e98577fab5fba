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
#include "qnav/evaluation/shards.hpp"
#include "qnav/navigation/navigator.hpp"

namespace qnav {

struct EvaluationOptions {
  std::filesystem::path dataset_dir;  // holds episodes.json and goal_images/
  std::filesystem::path out_dir;
  int max_episodes = 0;               // 0 = all
  std::vector<Difficulty> difficulties{Difficulty::easy, Difficulty::medium, Difficulty::hard};
  std::vector<std::string> episode_ids;  // only these (in the dataset's order); empty = all
  bool pictures = true;
  // The occupancy map with the action nodes: "episode" (the last decision, beside the top-down
  // picture), "decisions" (also pictures/<episode>/decision_NNN.png) or "none".
  std::string map_pictures = "episode";
  bool progress = true;
  std::string title = "qnav evaluation";
  Shard shard;  // not active: every selected episode
};

struct EvaluationReport {
  Summary summary;
  int episodes = 0;  // in the evaluated set
  int run = 0;       // run now
  int resumed = 0;   // already finished in the results folder
  int errors = 0;    // episodes ended by a plugin exception
  int time_limited = 0;  // episodes ended by eval.episode_time_limit_s (worker processes only)
  // Episodes whose worker process died (a crash, a kill) while running them, "id (how)": they
  // have no record, and rerunning the same command runs them.
  std::vector<std::string> lost;
};

// The smallest distance between the flown path (frame positions joined by chords) and the true
// geometry, metres; -1 for an empty path.
double min_clearance(const GroundTruth& truth, const std::vector<Eigen::Vector3d>& path);

// Judges one finished navigation with ground truth and fills the record.
EpisodeRecord judge_episode(const Episode& episode, const NavigationOutcome& outcome, const GroundTruth& truth,
                            double success_distance);

// The configured stages whose plugin type reads ground truth (PluginInfo::oracle), in pipeline
// order: what every summary of the pipeline's records names.
std::vector<OracleStage> oracle_stages(const std::vector<PipelineEntry>& entries);

// The episodes a run evaluates, in the dataset's order: those of options.episode_ids (all when
// empty; an id the dataset lacks is a qnav::ConfigError naming it) of options.difficulties, the
// first options.max_episodes of them, then options.shard's share. `unsharded` receives the
// selection before the shard is taken.
std::vector<const Episode*> select_episodes(const Dataset& dataset, const EvaluationOptions& options,
                                            std::vector<const Episode*>* unsharded = nullptr);
// select_episodes() for a run into options.out_dir: a shard also writes its stamp (the
// unsharded selection it is a share of) there, for qnav merge.
std::vector<const Episode*> select_episodes_for_run(const Dataset& dataset, const EvaluationOptions& options);

// The record of an episode that ended without a navigation to judge (a plugin error, the time
// limit): the episode's own fields, `termination` and `reason`.
EpisodeRecord unjudged_record(const Episode& episode, Termination termination, const std::string& reason);

// Runs one episode in this process, judges it and writes its pictures (options.pictures). A
// plugin exception becomes a record with termination `error`; a ConfigError propagates (a
// broken pipeline would fail every episode).
EpisodeRecord run_episode(Pipeline& pipeline, const Episode& episode, const EvaluationOptions& options);

// Summarises the folder's records of `selected`, in the order of `selected` (the dataset's:
// the same numbers whatever order the records were written in), and writes summary.json and
// summary.md.
Summary write_run_summary(const ResultsFolder& results, const std::vector<const Episode*>& selected,
                          std::vector<OracleStage> oracles, const std::string& title);

// Runs the selected episodes in this process, one after the other (qnav eval with
// eval.workers=1 and no time limit; evaluate_in_workers in workers.hpp runs them in worker
// processes). Writes summary.md and summary.json naming the pipeline's oracle stages.
EvaluationReport evaluate(Pipeline& pipeline, const std::string& config_yaml, const Dataset& dataset,
                          const EvaluationOptions& options);

}  // namespace qnav

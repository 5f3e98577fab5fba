#include "qnav/evaluation/evaluator.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "qnav/error.hpp"
#include "qnav/evaluation/map_picture.hpp"
#include "qnav/evaluation/success.hpp"
#include "qnav/evaluation/topdown_picture.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/image_io.hpp"
#include "qnav/progress.hpp"

namespace qnav {

namespace {
EpisodeRecord base_record(const Episode& e) {
  EpisodeRecord r;
  r.episode_id = e.episode_id;
  r.scene_id = e.scene_id;
  r.difficulty = e.difficulty;
  r.goal_object_id = e.goal_object_id;
  r.object_category = e.object_category;
  r.geodesic_distance = e.geodesic_distance;
  r.final_pose = e.start;
  return r;
}
// Keeps each decision's action nodes for the map pictures, and writes one picture per
// decision when asked to.
class MapPictureRecorder final : public NavigationObserver {
 public:
  MapPictureRecorder(std::filesystem::path decisions_dir, bool per_decision, std::filesystem::path memory_dir)
      : dir_(std::move(decisions_dir)), per_decision_(per_decision), memory_dir_(std::move(memory_dir)) {}
  // The memory graph after each decision's perception: kept for the pictures, and written as
  // memory_dir/decision_NNN.json when eval.memory_json asks for it.
  void on_memory(int step, const MemoryGraph& memory) override {
    memory_ = memory;
    has_memory_ = true;
    if (memory_dir_.empty() || !error_.empty()) return;
    try {
      std::filesystem::create_directories(memory_dir_);
      char name[32];
      std::snprintf(name, sizeof(name), "decision_%03d.json", step);
      std::ofstream out(memory_dir_ / name);
      memory.write_json(out);
      if (!out) throw Error("cannot write " + (memory_dir_ / name).string());
    } catch (const std::exception& e) {
      error_ = e.what();
    }
  }
  void on_decision(int step, const Observation& obs, const OccupancyMap* map, const std::vector<ActionNode>& nodes,
                   int chosen) override {
    nodes_ = nodes;
    chosen_ = chosen;
    if (!per_decision_ || !map || !error_.empty()) return;
    try {  // a picture that cannot be written must not end the episode
      std::filesystem::create_directories(dir_);
      char name[32];
      std::snprintf(name, sizeof(name), "decision_%03d.png", step);
      write_png(dir_ / name, draw_map_picture(*map, nodes, chosen, trail_, obs.pose, {}, memory()));
    } catch (const std::exception& e) {
      error_ = e.what();
    }
  }
  const std::string& error() const { return error_; }
  void on_frame(const Observation& obs, const OccupancyMap*, double) override { trail_.push_back(obs.pose.position); }
  // The map at the end of the episode with the last decision's nodes.
  void write_final(const std::filesystem::path& file, const OccupancyMap& map, const Pose& pose) const {
    write_png(file, draw_map_picture(map, nodes_, chosen_, trail_, pose, {}, memory()));
  }

 private:
  std::filesystem::path dir_;
  bool per_decision_;
  std::vector<ActionNode> nodes_;
  int chosen_ = -1;
  const MemoryGraph* memory() const { return has_memory_ ? &memory_ : nullptr; }
  std::vector<Eigen::Vector3d> trail_;  // every frame's position: the flown path
  std::filesystem::path memory_dir_;    // "" = no JSON
  MemoryGraph memory_;
  bool has_memory_ = false;
  std::string error_;
};

}  // namespace

EpisodeRecord judge_episode(const Episode& episode, const NavigationOutcome& o, const GroundTruth& truth,
                            double success_distance) {
  EpisodeRecord r = base_record(episode);
  r.termination = o.termination;
  r.reason = o.reason;
  r.steps = o.steps;
  r.frames = o.frames;
  r.path_length = o.path_length;
  r.trajectory = o.trajectory;
  r.object_nodes = o.object_nodes;
  r.observation_nodes = o.observation_nodes;
  r.shortcut_triggers = o.shortcut_triggers;
  r.final_pose = o.final_observation.pose;
  r.stopped = o.termination == Termination::stopped;
  r.collided = o.termination == Termination::collision;
  const SuccessJudgement j = judge_success(truth, episode.goal_object_id, r.final_pose, r.stopped, success_distance);
  r.final_distance = j.distance;
  r.final_visible_pixels = j.visible_pixels;
  r.success = j.success;
  r.spl = success_weighted_path_length(r.success, r.geodesic_distance, r.path_length);
  return r;
}

std::vector<OracleStage> oracle_stages(const std::vector<PipelineEntry>& entries) {
  std::vector<OracleStage> out;
  for (const auto& e : entries)
    if (e.info && e.info->oracle) out.push_back({e.key_path, e.info->type});
  return out;
}

EvaluationReport evaluate(Pipeline& p, const std::string& config_yaml, const Dataset& dataset,
                          const EvaluationOptions& opt) {
  if (!p.environment) throw ConfigError("pipeline.environment: evaluation needs an environment");
  const DatasetStamp stamp = dataset_stamp(dataset, opt.dataset_dir);
  ResultsFolder results(opt.out_dir, config_yaml, &stamp);

  std::vector<const Episode*> selected;
  for (const auto& e : dataset.episodes)
    if (std::find(opt.difficulties.begin(), opt.difficulties.end(), e.difficulty) != opt.difficulties.end())
      selected.push_back(&e);
  if (opt.max_episodes > 0 && static_cast<int>(selected.size()) > opt.max_episodes) selected.resize(opt.max_episodes);

  EvaluationReport report;
  report.episodes = static_cast<int>(selected.size());
  NavigatorOptions nav;
  nav.step_limit = p.settings.task.step_limit;
  nav.max_planning_failures = p.settings.eval.max_planning_failures;
  Progress progress("eval", report.episodes, stderr);

  for (const Episode* ep : selected) {
    if (results.is_finished(ep->episode_id)) {
      ++report.resumed;
      if (opt.progress) progress.tick(ep->episode_id + ": already done");
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    EpisodeRecord record;
    ImageRGB goal, final_view;
    const bool map_pictures = opt.pictures && opt.map_pictures != "none" && p.occupancy_map;
    const std::filesystem::path picture = results.picture_path(ep->episode_id);
    MapPictureRecorder recorder(picture.parent_path() / ep->episode_id, opt.map_pictures == "decisions",
                                p.settings.eval.memory_json ? opt.out_dir / "memory" / ep->episode_id
                                                            : std::filesystem::path());
    const bool observe = map_pictures || p.settings.eval.memory_json;
    try {
      goal = p.environment->goal_image(*ep, opt.dataset_dir);
      const NavigationOutcome outcome = navigate(p, *ep, goal, nav, observe ? &recorder : nullptr);
      final_view = outcome.final_observation.rgb;
      const GroundTruth* truth = p.environment->ground_truth();
      if (!truth) throw Error("environment '" + p.environment->dataset_name() + "' has no ground truth to judge episodes");
      record = judge_episode(*ep, outcome, *truth, p.settings.task.success_distance);
    } catch (const ConfigError&) {
      throw;  // a broken pipeline fails every episode: stop now, keep what is finished
    } catch (const std::exception& e) {
      record = base_record(*ep);
      record.termination = Termination::error;
      record.reason = e.what();
      ++report.errors;
    }
    record.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (opt.pictures && record.termination != Termination::error) {  // the scene may not have loaded
      try {
        if (const GroundTruth* truth = p.environment->ground_truth())
          write_png(picture, draw_topdown_picture(truth->top_down_map(), record, truth->instance(ep->goal_object_id),
                                                  *ep, goal, final_view));
        if (map_pictures)
          recorder.write_final(picture.parent_path() / (ep->episode_id + "_map.png"), *p.occupancy_map,
                               record.final_pose);
        if (!recorder.error().empty()) throw Error("decision pictures: " + recorder.error());
      } catch (const std::exception& e) {
        record.reason += std::string(record.reason.empty() ? "" : "; ") + "picture failed: " + e.what();
      }
    }
    results.append(record);
    ++report.run;
    if (opt.progress)
      progress.tick(ep->episode_id + ": " + (record.success ? "success" : to_string(record.termination)));
  }
  if (opt.progress) progress.finish();

  std::vector<EpisodeRecord> in_set;
  for (const Episode* ep : selected)
    for (const auto& r : results.finished())
      if (r.episode_id == ep->episode_id) in_set.push_back(r);
  report.summary = summarize(in_set);
  report.summary.oracles = oracle_stages(p.entries);
  results.write_summary(report.summary, opt.title);
  return report;
}

}  // namespace qnav

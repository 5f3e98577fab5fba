#include "qnav/evaluation/evaluator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "qnav/error.hpp"
#include "qnav/evaluation/contact_map.hpp"
#include "qnav/evaluation/flight_picture.hpp"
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
    if (chosen < 0) tour_.clear();
    if (!per_decision_ || !map || !error_.empty()) return;
    try {  // a picture that cannot be written must not end the episode
      std::filesystem::create_directories(dir_);
      char name[32];
      std::snprintf(name, sizeof(name), "decision_%03d.png", step);
      write_png(dir_ / name, draw_map_picture(*map, nodes, chosen, trail_, obs.pose, {}, memory(), &tour_));
    } catch (const std::exception& e) {
      error_ = e.what();
    }
  }
  void on_tour(int, const std::vector<Viewpoint>& tour) override { tour_ = tour; }
  const std::string& error() const { return error_; }
  void on_frame(const Observation& obs, const OccupancyMap*, double) override { trail_.push_back(obs.pose.position); }
  // The map at the end of the episode with the last decision's nodes.
  void write_final(const std::filesystem::path& file, const OccupancyMap& map, const Pose& pose) const {
    write_png(file, draw_map_picture(map, nodes_, chosen_, trail_, pose, {}, memory(), &tour_));
  }

 private:
  std::filesystem::path dir_;
  bool per_decision_;
  std::vector<ActionNode> nodes_;
  int chosen_ = -1;
  std::vector<Viewpoint> tour_;  // the last decision's policy plan (empty: none)
  const MemoryGraph* memory() const { return has_memory_ ? &memory_ : nullptr; }
  std::vector<Eigen::Vector3d> trail_;  // every frame's position: the flown path
  std::filesystem::path memory_dir_;    // "" = no JSON
  MemoryGraph memory_;
  bool has_memory_ = false;
  std::string error_;
};

}  // namespace

// The smallest distance between the flown path and the true geometry, the body's centre to the
// nearest surface: the frames' positions (camera rate) joined by straight chords, each sampled
// every 5 cm (at 2 m/s and 10 Hz a chord is 0.2 m and bends from the flown curve by millimetres).
double min_clearance(const GroundTruth& truth, const std::vector<Eigen::Vector3d>& path) {
  if (path.empty()) return -1.0;
  double best = truth.clearance(path.front());
  for (size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector3d d = path[i] - path[i - 1];
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / 0.05)));
    for (int k = 1; k <= n; ++k) best = std::min(best, truth.clearance(path[i - 1] + d * (static_cast<double>(k) / n)));
  }
  return best;
}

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
  r.flight_time = o.flight.flight_time;
  r.max_speed = o.flight.max_speed;
  r.max_acceleration = o.flight.max_acceleration;
  r.max_reference_speed = o.flight.max_reference_speed;
  r.max_reference_acceleration = o.flight.max_reference_acceleration;
  r.min_clearance = min_clearance(truth, o.trajectory);
  r.flight_interruptions = o.flight.interruptions;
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

std::vector<const Episode*> select_episodes(const Dataset& dataset, const EvaluationOptions& opt,
                                            std::vector<const Episode*>* unsharded) {
  for (const auto& id : opt.episode_ids)
    if (std::none_of(dataset.episodes.begin(), dataset.episodes.end(), [&](const Episode& e) { return e.episode_id == id; }))
      throw ConfigError("eval.episode_ids: '" + id + "' is not an episode of the dataset in " + opt.dataset_dir.string() +
                        " (" + std::to_string(dataset.episodes.size()) + " episodes, e.g. '" +
                        (dataset.episodes.empty() ? std::string() : dataset.episodes.front().episode_id) + "')");
  std::vector<const Episode*> selected;
  for (const auto& e : dataset.episodes) {
    if (!opt.episode_ids.empty() &&
        std::find(opt.episode_ids.begin(), opt.episode_ids.end(), e.episode_id) == opt.episode_ids.end())
      continue;
    if (std::find(opt.difficulties.begin(), opt.difficulties.end(), e.difficulty) != opt.difficulties.end())
      selected.push_back(&e);
  }
  if (opt.max_episodes > 0 && static_cast<int>(selected.size()) > opt.max_episodes) selected.resize(opt.max_episodes);
  if (unsharded) *unsharded = selected;
  if (!opt.shard.active()) return selected;
  std::vector<const Episode*> mine;
  for (size_t i = 0; i < selected.size(); ++i)
    if (opt.shard.contains(i)) mine.push_back(selected[i]);
  return mine;
}

EpisodeRecord unjudged_record(const Episode& episode, Termination termination, const std::string& reason) {
  EpisodeRecord r = base_record(episode);
  r.termination = termination;
  r.reason = reason;
  return r;
}

EpisodeRecord run_episode(Pipeline& p, const Episode& episode, const EvaluationOptions& opt) {
  const Episode* ep = &episode;
  NavigatorOptions nav;
  nav.step_limit = p.settings.task.step_limit;
  nav.max_flight_time = p.settings.task.max_flight_time;
  nav.max_planning_failures = p.settings.eval.max_planning_failures;
  const auto t0 = std::chrono::steady_clock::now();
  EpisodeRecord record;
  ImageRGB goal, final_view;
  const bool map_pictures = opt.pictures && opt.map_pictures != "none" && p.occupancy_map;
  const std::filesystem::path picture = ResultsFolder::picture_path(opt.out_dir, ep->episode_id);
  MapPictureRecorder recorder(picture.parent_path() / ep->episode_id, opt.map_pictures == "decisions",
                              p.settings.eval.memory_json ? opt.out_dir / "memory" / ep->episode_id
                                                          : std::filesystem::path());
  const bool observe = map_pictures || p.settings.eval.memory_json;
  std::vector<TelemetrySample> telemetry;
  try {
    goal = p.environment->goal_image(*ep, opt.dataset_dir);
    NavigationOutcome outcome = navigate(p, *ep, goal, nav, observe ? &recorder : nullptr);
    final_view = outcome.final_observation.rgb;
    telemetry = std::move(outcome.flight.telemetry);
    const GroundTruth* truth = p.environment->ground_truth();
    if (!truth) throw Error("environment '" + p.environment->dataset_name() + "' has no ground truth to judge episodes");
    record = judge_episode(*ep, outcome, *truth, p.settings.task.success_distance);
    if (record.collided && p.occupancy_map)
      record.reason += " (" +
                       describe(map_at_contact(*p.occupancy_map, record.final_pose.position, p.settings.agent.body_radius)) +
                       ")";
  } catch (const ConfigError&) {
    throw;  // a broken pipeline fails every episode: stop now, keep what is finished
  } catch (const std::exception& e) {
    record = unjudged_record(*ep, Termination::error, e.what());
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
      if (p.settings.eval.flight_pictures && !telemetry.empty())
        write_png(picture.parent_path() / (ep->episode_id + "_flight.png"),
                  draw_flight_picture(telemetry, p.settings.agent.v_max, p.settings.agent.a_max));
    } catch (const std::exception& e) {
      record.reason += std::string(record.reason.empty() ? "" : "; ") + "picture failed: " + e.what();
    }
  }
  return record;
}

Summary write_run_summary(const ResultsFolder& results, const std::vector<const Episode*>& selected,
                          std::vector<OracleStage> oracles, const std::string& title) {
  std::map<std::string, const EpisodeRecord*> by_id;
  for (const auto& r : results.finished()) by_id.emplace(r.episode_id, &r);
  std::vector<EpisodeRecord> in_set;
  for (const Episode* ep : selected) {
    const auto it = by_id.find(ep->episode_id);
    if (it != by_id.end()) in_set.push_back(*it->second);
  }
  Summary summary = summarize(in_set);
  summary.oracles = std::move(oracles);
  results.write_summary(summary, title);
  return summary;
}

std::vector<const Episode*> select_episodes_for_run(const Dataset& dataset, const EvaluationOptions& opt) {
  std::vector<const Episode*> unsharded;
  std::vector<const Episode*> selected = select_episodes(dataset, opt, &unsharded);
  if (opt.shard.active()) {
    std::vector<std::string> ids;
    for (const Episode* e : unsharded) ids.push_back(e->episode_id);
    write_shard_stamp(opt.out_dir, opt.shard, ids);
  }
  return selected;
}

EvaluationReport evaluate(Pipeline& p, const std::string& config_yaml, const Dataset& dataset,
                          const EvaluationOptions& opt) {
  if (!p.environment) throw ConfigError("pipeline.environment: evaluation needs an environment");
  const DatasetStamp stamp = dataset_stamp(dataset, opt.dataset_dir);
  const ResultsWriterLock writer(opt.out_dir);
  ResultsFolder results(opt.out_dir, config_yaml, &stamp);
  const std::vector<const Episode*> selected = select_episodes_for_run(dataset, opt);

  EvaluationReport report;
  report.episodes = static_cast<int>(selected.size());
  Progress progress("eval", report.episodes, stderr);

  for (const Episode* ep : selected) {
    if (results.is_finished(ep->episode_id)) {
      ++report.resumed;
      if (opt.progress) progress.tick(ep->episode_id + ": already done");
      continue;
    }
    const EpisodeRecord record = run_episode(p, *ep, opt);
    if (record.termination == Termination::error) ++report.errors;
    results.append(record);
    ++report.run;
    if (opt.progress)
      progress.tick(ep->episode_id + ": " + (record.success ? "success" : to_string(record.termination)));
  }
  if (opt.progress) progress.finish();

  report.summary = write_run_summary(results, selected, oracle_stages(p.entries), opt.title);
  return report;
}

}  // namespace qnav

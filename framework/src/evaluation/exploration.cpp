#include "qnav/evaluation/exploration.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <map>
#include <random>
#include <set>
#include <opencv2/imgproc.hpp>

#include "qnav/error.hpp"
#include "qnav/evaluation/topdown_picture.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/navigation/navigator.hpp"
#include "qnav/progress.hpp"

namespace qnav {

namespace {

// Counts, after every frame, how much of the scene's free space the map knows.
class ExplorationRecorder final : public NavigationObserver {
 public:
  ExplorationRecorder(const Environment& env, ExplorationCurve& curve) : env_(env), curve_(curve) {}
  void on_frame(const Observation& obs, const OccupancyMap* map, double path_length) override {
    if (!map) return;
    if (space_.empty()) {
      const GroundTruth* truth = env_.ground_truth();
      if (!truth) throw Error("environment '" + env_.dataset_name() + "' has no ground truth to measure exploration");
      space_ = truth->explorable_space(obs.pose.position);
      if (space_.empty())
        throw Error("environment '" + env_.dataset_name() + "' reports no explorable space around the start");
      curve_.explorable_voxels = space_.size();
    }
    size_t known = 0;
    for (const auto& p : space_) known += map->state(p) != VoxelState::unknown;
    curve_.points.emplace_back(path_length, static_cast<double>(known) / static_cast<double>(space_.size()));
    trajectory_.push_back(obs.pose.position);
  }
  const std::vector<Eigen::Vector3d>& trajectory() const { return trajectory_; }
  // The explorable voxels the map has not observed, one per (x, y) column.
  std::vector<Eigen::Vector3d> unseen_columns(const OccupancyMap& map) const {
    std::vector<Eigen::Vector3d> out;
    std::set<std::pair<long, long>> columns;
    const double res = map.resolution();
    for (const auto& p : space_)
      if (map.state(p) == VoxelState::unknown &&
          columns.emplace(std::lround(std::floor(p.x() / res)), std::lround(std::floor(p.y() / res))).second)
        out.push_back(p);
    return out;
  }

 private:
  const Environment& env_;
  ExplorationCurve& curve_;
  std::vector<Eigen::Vector3d> space_;
  std::vector<Eigen::Vector3d> trajectory_;
};

}  // namespace

std::vector<ExplorationCurve> run_exploration(Pipeline& p, const Dataset& dataset, const ExplorationOptions& opt) {
  if (!p.environment) throw ConfigError("pipeline.environment: exploration needs an environment");
  if (!p.occupancy_map) throw ConfigError("pipeline.occupancy_map: exploration is measured on the map");
  if (opt.starts_per_scene < 1)
    throw ConfigError("explore.starts_per_scene: " + std::to_string(opt.starts_per_scene) + ", expected at least 1");
  // The first episodes of each scene give the starts, scene by scene in the dataset's order.
  std::vector<std::string> scenes;
  std::map<std::string, std::vector<const Episode*>> by_scene;
  for (const auto& e : dataset.episodes) {
    auto& list = by_scene[e.scene_id];
    if (list.empty()) scenes.push_back(e.scene_id);
    if (static_cast<int>(list.size()) < opt.starts_per_scene) list.push_back(&e);
  }
  if (opt.max_scenes > 0 && static_cast<int>(scenes.size()) > opt.max_scenes) scenes.resize(opt.max_scenes);
  std::vector<const Episode*> starts;
  for (const auto& scene : scenes) starts.insert(starts.end(), by_scene[scene].begin(), by_scene[scene].end());
  NavigatorOptions nav;
  nav.step_limit = opt.max_decisions;
  nav.max_path_length = opt.max_path_length;
  nav.max_planning_failures = p.settings.eval.max_planning_failures;
  nav.require_stop_criterion = false;
  std::vector<ExplorationCurve> out;
  Progress progress("explore", static_cast<int>(starts.size()), stderr);
  for (const Episode* e : starts) {
    ExplorationCurve curve;
    curve.scene_id = e->scene_id;
    curve.episode_id = e->episode_id;
    const auto t0 = std::chrono::steady_clock::now();
    ExplorationRecorder recorder(*p.environment, curve);
    Pose final_pose = e->start;
    try {
      const ImageRGB no_goal;
      const NavigationOutcome o = navigate(p, *e, no_goal, nav, &recorder);
      curve.termination = to_string(o.termination) + (o.reason.empty() ? "" : ": " + o.reason);
      final_pose = o.final_observation.pose;
      curve.flight_time = o.flight.flight_time;
    } catch (const ConfigError&) {
      throw;
    } catch (const std::exception& ex) {
      curve.termination = std::string("error: ") + ex.what();  // recorded; the curve so far is kept
    }
    if (opt.pictures && !curve.points.empty()) {
      if (const GroundTruth* truth = p.environment->ground_truth()) {
        char title[160];
        std::snprintf(title, sizeof title, "%s  %.2f after %.1f m (orange: unseen)", e->scene_id.c_str(),
                      curve.points.back().second, curve.points.back().first);
        curve.picture = draw_exploration_picture(truth->top_down_map(), recorder.trajectory(), e->start.position,
                                                 final_pose, recorder.unseen_columns(*p.occupancy_map),
                                                 p.occupancy_map->resolution(), title);
      }
    }
    curve.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (opt.progress) progress.tick(e->scene_id + " from " + e->episode_id + ": " + curve.termination);
    out.push_back(std::move(curve));
  }
  if (opt.progress) progress.finish();
  return out;
}

double fraction_at(const ExplorationCurve& c, double distance) {
  double f = 0.0;
  for (const auto& [d, v] : c.points) {
    if (d > distance + 1e-9) break;
    f = v;
  }
  return f;
}

std::vector<double> mean_curve(const std::vector<ExplorationCurve>& curves, double max_distance, double step) {
  std::vector<double> mean;
  if (curves.empty() || step <= 0) return mean;
  for (double d = 0.0; d <= max_distance + 1e-9; d += step) {
    double sum = 0.0;
    for (const auto& c : curves) sum += fraction_at(c, d);
    mean.push_back(sum / static_cast<double>(curves.size()));
  }
  return mean;
}

double area_under_curve(const std::vector<double>& mean, double step) {
  if (mean.size() < 2) return mean.empty() ? 0.0 : mean.front();
  double area = 0.0;
  for (size_t i = 1; i < mean.size(); ++i) area += 0.5 * (mean[i - 1] + mean[i]) * step;
  return area / (step * static_cast<double>(mean.size() - 1));
}

double run_area(const ExplorationCurve& c, double max_distance, double step) {
  return area_under_curve(mean_curve({c}, max_distance, step), step);
}

namespace {

// Per scene (first-seen order): the AUCs of its runs.
std::vector<std::pair<std::string, std::vector<double>>> areas_by_scene(const std::vector<ExplorationCurve>& runs,
                                                                        double max_distance, double step) {
  std::vector<std::pair<std::string, std::vector<double>>> out;
  std::map<std::string, size_t> index;
  for (const auto& c : runs) {
    auto [it, fresh] = index.emplace(c.scene_id, out.size());
    if (fresh) out.push_back({c.scene_id, {}});
    out[it->second].second.push_back(run_area(c, max_distance, step));
  }
  return out;
}

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

}  // namespace

AreaInterval scene_bootstrap_area(const std::vector<ExplorationCurve>& runs, double max_distance, double step,
                                  int resamples, std::uint64_t seed) {
  AreaInterval out;
  std::vector<std::pair<double, double>> groups;  // per scene: the sum of its runs' AUCs, their count
  double sum = 0.0;
  size_t count = 0;
  for (const auto& [id, areas] : areas_by_scene(runs, max_distance, step)) {
    double s = 0.0;
    for (double a : areas) s += a;
    groups.push_back({s, static_cast<double>(areas.size())});
    sum += s;
    count += areas.size();
  }
  out.scenes = static_cast<int>(groups.size());
  if (groups.empty()) return out;
  out.value = sum / static_cast<double>(count);
  std::mt19937_64 rng(seed);
  out.ci = bootstrap_mean_interval(groups, resamples, rng);
  return out;
}

PairedAreaInterval paired_scene_bootstrap_area(const std::vector<ExplorationCurve>& a,
                                               const std::vector<ExplorationCurve>& b, double max_distance,
                                               double step, int resamples, std::uint64_t seed) {
  std::map<std::string, double> mean_b;
  for (const auto& [id, areas] : areas_by_scene(b, max_distance, step)) mean_b[id] = mean_of(areas);
  std::vector<std::pair<double, double>> diffs;  // per scene: the difference of the means, one sample
  PairedAreaInterval out;
  double sum = 0.0;
  for (const auto& [id, areas] : areas_by_scene(a, max_distance, step)) {
    const auto it = mean_b.find(id);
    if (it == mean_b.end()) continue;
    const double d = mean_of(areas) - it->second;
    diffs.push_back({d, 1});
    sum += d;
    out.better += d > 0;
    out.worse += d < 0;
  }
  out.scenes = static_cast<int>(diffs.size());
  if (diffs.empty()) return out;
  out.value = sum / static_cast<double>(diffs.size());
  std::mt19937_64 rng(seed);
  out.ci = bootstrap_mean_interval(diffs, resamples, rng);
  return out;
}

ImageRGB plot_exploration(const std::vector<LabelledCurves>& methods, double max_distance) {
  const int W = 800, H = 520, left = 70, right = 20, top = 40, bottom = 60;
  cv::Mat m(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const double pw = W - left - right, ph = H - top - bottom;
  auto px = [&](double d, double f) {
    return cv::Point(left + static_cast<int>(std::lround(pw * std::clamp(d / max_distance, 0.0, 1.0))),
                     top + static_cast<int>(std::lround(ph * (1.0 - std::clamp(f, 0.0, 1.0)))));
  };
  for (int i = 0; i <= 10; ++i) {  // grid and axes
    const double f = i / 10.0, d = max_distance * i / 10.0;
    cv::line(m, px(0, f), px(max_distance, f), cv::Scalar(230, 230, 230), 1);
    cv::line(m, px(d, 0), px(d, 1), cv::Scalar(230, 230, 230), 1);
    char label[32];
    std::snprintf(label, sizeof(label), "%.1f", f);
    cv::putText(m, label, px(0, f) + cv::Point(-40, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    std::snprintf(label, sizeof(label), "%.0f", d);
    cv::putText(m, label, px(d, 0) + cv::Point(-8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  cv::rectangle(m, px(0, 1), px(max_distance, 0), cv::Scalar(80, 80, 80), 1);
  cv::putText(m, "distance flown (m)", cv::Point(left + static_cast<int>(pw / 2) - 70, H - 15), cv::FONT_HERSHEY_SIMPLEX,
              0.55, cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
  cv::putText(m, "explored fraction of free space", cv::Point(left, 25), cv::FONT_HERSHEY_SIMPLEX, 0.55,
              cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
  const cv::Scalar colours[] = {{220, 40, 40}, {30, 90, 230}, {30, 160, 60}, {200, 120, 0}, {140, 40, 180}};
  const double step = max_distance / 200.0;
  for (size_t k = 0; k < methods.size(); ++k) {
    const cv::Scalar col = colours[k % 5];
    const cv::Scalar faint = (col + cv::Scalar(255, 255, 255) * 2) / 3;
    for (const auto& c : methods[k].curves) {
      std::vector<cv::Point> line;
      for (const auto& [d, f] : c.points) line.push_back(px(d, f));
      if (line.size() >= 2) cv::polylines(m, line, false, faint, 1, cv::LINE_AA);
    }
    const std::vector<double> mean = mean_curve(methods[k].curves, max_distance, step);
    std::vector<cv::Point> line;
    for (size_t i = 0; i < mean.size(); ++i) line.push_back(px(i * step, mean[i]));
    if (line.size() >= 2) cv::polylines(m, line, false, col, 3, cv::LINE_AA);
    char label[160];
    std::snprintf(label, sizeof(label), "%s  (AUC %.3f)", methods[k].label.c_str(), area_under_curve(mean, step));
    cv::putText(m, label, cv::Point(left + 15, top + 25 + 22 * static_cast<int>(k)), cv::FONT_HERSHEY_SIMPLEX, 0.55, col,
                2, cv::LINE_AA);
  }
  ImageRGB img(W, H);
  std::memcpy(img.data.data(), m.data, img.data.size());
  return img;
}

}  // namespace qnav

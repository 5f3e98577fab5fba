#include "qnav/siamese_stop/pair_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>

#include "qnav/error.hpp"
#include "qnav/evaluation/success.hpp"

namespace qnav::siamese {

namespace {

constexpr double kDeg = M_PI / 180.0;

struct SceneExtent {
  double floor = 0.0;
  Eigen::AlignedBox3d box;
};

// The floor is where the lowest furniture stands; the scene spans its furniture.
SceneExtent scene_extent(const GroundTruth& truth) {
  SceneExtent e;
  double floor = std::numeric_limits<double>::infinity();
  for (const auto& i : truth.instances()) {
    e.box.extend(i.box);
    floor = std::min(floor, i.box.min().z());
  }
  e.floor = std::isfinite(floor) ? floor : 0.0;
  return e;
}

// A point at horizontal bearing `theta` from the box centre whose distance to the box is about
// `d` (stepping outwards from the centre).
Eigen::Vector3d point_near_box(const Eigen::AlignedBox3d& box, double d, double theta, double z) {
  const Eigen::Vector3d c = box.center();
  const Eigen::Vector3d dir(std::cos(theta), std::sin(theta), 0.0);
  Eigen::Vector3d p(c.x(), c.y(), z);
  for (double r = 0.0; r < 20.0; r += 0.05) {
    p = Eigen::Vector3d(c.x(), c.y(), z) + r * dir;
    if (box.exteriorDistance(p) >= d) break;
  }
  return p;
}

// Yaw towards `target` from `p`, with Gaussian jitter: views that face the object only roughly,
// as views along a flight do.
double facing(const Eigen::Vector3d& p, const Eigen::Vector3d& target, double jitter, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, jitter);
  return std::atan2(target.y() - p.y(), target.x() - p.x()) + noise(rng);
}

}  // namespace

EpisodeSamples sample_episode(Environment& env, const GroundTruth& truth, Perception& perception,
                              const MemoryGraph& memory, const Episode& episode, const ImageRGB& goal_image,
                              FeatureMatcher* matcher, bool use_matcher, const SamplerOptions& o, std::mt19937_64& rng,
                              PairSet& set) {
  if (use_matcher && !matcher) throw Error("pair sampler: the matcher count is wanted but no feature matcher is configured");
  perception.reset(goal_image, std::hash<std::string>{}(episode.episode_id));
  const GoalDescription& goal = memory.goal();
  EpisodeSamples out;
  if (!goal.has_object) {
    out.goal_object = false;
    return out;
  }
  const int goal_index = set.add_goal(goal.visual, goal.object_visual);
  const ObjectInstance* target = truth.instance(episode.goal_object_id);
  if (!target) throw Error("episode " + episode.episode_id + ": no goal instance " + std::to_string(episode.goal_object_id));
  const SceneExtent extent = scene_extent(truth);
  std::vector<const ObjectInstance*> same;
  for (const auto& i : truth.instances())
    if (i.id != target->id && i.category == target->category) same.push_back(&i);

  std::uniform_real_distribution<double> unit(0.0, 1.0), angle(-M_PI, M_PI);
  auto height = [&] { return extent.floor + o.min_height + (o.max_height - o.min_height) * unit(rng); };
  auto between = [&](double a, double b) { return a + (b - a) * unit(rng); };
  const double jitter = o.yaw_jitter_deg * kDeg;
  const double near_max = std::max(0.1, o.success_distance - 0.05);

  // Proposes one pose of a kind; std::nullopt when the draw is unusable.
  auto propose = [&](const std::string& kind) -> std::optional<Pose> {
    const ObjectInstance* obj = target;
    double d = 0.0;
    if (kind == "near" || kind == "occluded") d = between(0.1, near_max);
    else if (kind == "far") d = between(o.far_min, o.far_max);
    else if (kind == "same_category") {
      if (same.empty()) return std::nullopt;
      obj = same[std::uniform_int_distribution<size_t>(0, same.size() - 1)(rng)];
      d = between(0.1, near_max);
    }
    Eigen::Vector3d p;
    double yaw;
    if (kind == "random") {
      const Eigen::Vector3d lo = extent.box.min(), hi = extent.box.max();
      p = Eigen::Vector3d(between(lo.x(), hi.x()), between(lo.y(), hi.y()), height());
      yaw = angle(rng);
    } else {
      p = point_near_box(obj->box, d, angle(rng), height());
      yaw = facing(p, obj->box.center(), jitter, rng);
    }
    if (truth.clearance(p) < o.clearance) return std::nullopt;
    const Pose pose = Pose::from_position_yaw(p, yaw);
    if (kind == "occluded" && truth.visible_pixels(target->id, pose) >= truth.min_visible_pixels()) return std::nullopt;
    return pose;
  };

  int step = 0;
  const std::pair<const char*, int> kinds[] = {
      {"near", o.near}, {"far", o.far}, {"occluded", o.occluded}, {"same_category", o.same_category}, {"random", o.random}};
  for (const auto& [kind, count] : kinds) {
    for (int k = 0; k < count; ++k) {
      std::optional<Pose> pose;
      for (int a = 0; a < o.attempts && !pose; ++a) pose = propose(kind);
      if (!pose) continue;
      const Observation obs = env.observe_at(*pose);
      const FramePerception frame = perception.observe(obs, step++);
      const int matches = use_matcher ? matcher->match(goal_image, obs.rgb).inliers : -1;
      const FrameFeatures f = frame_features(memory, frame, obs, use_matcher, matches, o.max_depth);
      const SuccessJudgement j = judge_success(truth, target->id, obs.pose, true, o.success_distance);
      std::vector<bool> labels(f.candidates.size(), false);
      if (j.success) {
        const InstanceImage ids = truth.instance_image(obs.pose);
        for (size_t i = 0; i < labels.size(); ++i) labels[i] = detection_share_on(frame.detections[i], ids, target->id) >= 0.5;
      }
      set.add_view(goal_index, episode.scene_id, kind, j.success, f, labels);
      ++out.views;
      out.positives += j.success;
    }
  }
  return out;
}

}  // namespace qnav::siamese

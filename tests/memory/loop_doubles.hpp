#pragma once
// Test doubles for the navigation loop's stages: scripted environments, generators, policies,
// planners, stops, detectors and encoders. Tests only; the product never links them.
#include <functional>
#include <map>
#include <vector>

#include "qnav/memory/perception.hpp"
#include "qnav/navigation/navigator.hpp"

namespace qnav::test {

// Flies every trajectory to its end instantly: `frames_per_flight` frames evenly along it (the
// last at its end), each handed to the loop's handler unless `hand_frames` is false; a handler
// answering false ends the flight at that frame (interrupted). The path length is the
// trajectory's (the flown part's). Optionally collides on the n-th execution.
class ScriptedEnvironment final : public Environment {
 public:
  Observation reset(const Episode& e) override {
    executions = 0;
    Observation o;
    o.pose = e.start;
    o.rgb = ImageRGB(8, 8, 100);
    o.depth = DepthImage(8, 8, 2.0f);
    return o;
  }
  using Environment::execute;
  ExecutionResult execute(const Trajectory& t, const FrameHandler& on_frame) override {
    ++executions;
    targets.push_back(t.samples.back().position);
    final_yaws.push_back(t.samples.back().yaw);
    ExecutionResult r;
    const Eigen::Vector3d a = t.samples.front().position, b = t.samples.back().position;
    for (int i = 0; i < frames_per_flight; ++i) {
      const double f = static_cast<double>(i + 1) / frames_per_flight;
      Observation o;
      o.pose = Pose::from_position_yaw(a + f * (b - a), t.samples.back().yaw);
      o.rgb = ImageRGB(8, 8, 100);
      o.depth = DepthImage(8, 8, 2.0f);
      r.frames.push_back(o);
      r.path_length = f * t.length();
      r.duration = f * t.duration();
      const bool last = i + 1 == frames_per_flight;
      if (!on_frame || !hand_frames) continue;
      FlightFrame ff;
      ff.observation = &r.frames.back();
      ff.index = i;
      ff.elapsed = r.duration;
      ff.path_length = r.path_length;
      ff.last = last;
      if (!on_frame(ff) && !last) {
        r.interrupted = true;
        break;
      }
    }
    r.velocity = Eigen::Vector3d(0.5 * executions, 0, 0);  // the state the next decision starts from
    r.collided = collide_on > 0 && executions == collide_on;
    return r;
  }
  std::string dataset_name() const override { return "scripted"; }
  void set_rgb_stride(int every) override { rgb_stride = every; }
  int rgb_stride = -1;  // what the loop asked for (-1: never asked)
  int executions = 0;
  int collide_on = 0;  // 0: never
  int frames_per_flight = 1;
  bool hand_frames = true;
  std::vector<Eigen::Vector3d> targets;
  std::vector<double> final_yaws;  // of each executed reference
};

// Offers the same nodes at every decision (or none); records what it was given.
class FixedNodes final : public NodeGenerator {
 public:
  std::vector<ActionNode> generate(const NodeGenerationInput& in) override {
    ++calls;
    saw_memory = saw_memory || in.memory != nullptr;
    if (in.objects) last_suspects = *in.objects;
    return nodes;
  }
  std::vector<ActionNode> nodes;
  int calls = 0;
  bool saw_memory = false;
  std::vector<SuspectedObject> last_suspects;
};

// Exploration nodes for the first `explore_calls` decisions, then none; at every decision one
// shortcut node per suspected object at `inspect_at` (cluster: the object node).
class ExploreThenInspect final : public NodeGenerator {
 public:
  std::vector<ActionNode> generate(const NodeGenerationInput& in) override {
    std::vector<ActionNode> out;
    if (calls++ < explore_calls) {
      ActionNode n;
      n.viewpoint.position = Eigen::Vector3d(calls, 0, 1);
      n.viewpoint.score = 1.0;
      out.push_back(n);
    }
    if (in.objects)
      for (const SuspectedObject& s : *in.objects) {
        ActionNode n;
        n.kind = ActionNode::Kind::shortcut;
        n.cluster = s.object_node;
        n.viewpoint.position = inspect_at;
        n.viewpoint.score = 0.5;
        out.push_back(n);
      }
    return out;
  }
  int explore_calls = 2;
  int calls = 0;
  Eigen::Vector3d inspect_at{0.0, 3.0, 1.0};
};

class HighestScore final : public SelectionPolicy {
 public:
  int select(const SelectionInput& in) override {
    int best = -1;
    for (int i = 0; i < static_cast<int>(in.nodes->size()); ++i)
      if (best < 0 || (*in.nodes)[i].viewpoint.score > (*in.nodes)[best].viewpoint.score) best = i;
    return best;
  }
};

// A straight two-sample trajectory, except to goals it is told to refuse.
class LinePlanner final : public TrajectoryPlanner {
 public:
  Trajectory plan(const PlannerInput& in) override {
    ++calls;
    Trajectory t;
    for (const auto& r : refuse)
      if ((r - in.goal.position).norm() < 1e-9) return t;
    t.samples.resize(2);
    t.samples[0].position = in.start.position;
    t.samples[1].t = 1.0;
    t.samples[1].position = in.goal.position;
    const Eigen::Vector3d way = in.goal.position - in.start.position;
    if (max_leg > 0 && way.norm() > max_leg) t.samples[1].position = in.start.position + way.normalized() * max_leg;
    t.samples[1].yaw = in.goal.yaw;
    return t;
  }
  // Takes control back at the first frame `interrupt_after` seconds or more into a flight (< 0: never).
  bool still_clear(const Trajectory&, double elapsed, const OccupancyMap*) override {
    ++checks;
    return interrupt_after < 0 || elapsed < interrupt_after - 1e-9;
  }
  std::vector<Eigen::Vector3d> refuse;
  double max_leg = -1;  // > 0: each trajectory flies at most this far towards the goal, m
  int calls = 0;
  int checks = 0;
  double interrupt_after = -1;
};

// Stops at decision `at` (-1: never); remembers whether it saw a memory graph.
class StopAt final : public StopCriterion {
 public:
  void reset(const ImageRGB&) override { decisions = 0; }
  StopDecision decide(const StopInput& in) override {
    saw_memory = saw_memory || in.memory != nullptr;
    StopDecision d;
    d.stop = at >= 0 && decisions++ == at;
    d.reason = "scripted";
    return d;
  }
  LastResort last_resort(const StopInput& in) override {
    ++last_resort_calls;
    saw_memory = saw_memory || in.memory != nullptr;
    return resort;
  }
  int at = -1;
  int decisions = 0;
  bool saw_memory = false;
  LastResort resort;  // what last_resort() answers (default: none)
  int last_resort_calls = 0;
};

// Reports the same detections on every image (the goal image included).
class FixedDetector final : public Detector {
 public:
  std::vector<Detection> detect(const DetectorInput& in) override {
    if (in.goal_image) ++goal_calls;
    return only_first < 0 || calls++ < only_first ? detections : std::vector<Detection>{};
  }
  std::vector<Detection> detections;
  int goal_calls = 0;
  int only_first = -1;  // >= 0: the detections only on the first this many images (I_g is the first)
  int calls = 0;
};

// Encodes every frame / object as the same unit vector.
class ConstantObservationEncoder final : public ObservationEncoder {
 public:
  std::vector<float> encode(const ImageRGB&) override { return {1.f, 0.f}; }
};
class ConstantObjectEncoder final : public ObjectEncoder {
 public:
  std::vector<std::vector<float>> encode(const ImageRGB&, const std::vector<Detection>& d) override {
    return std::vector<std::vector<float>>(d.size(), std::vector<float>{0.f, 1.f});
  }
};
class FixedMatcher final : public FeatureMatcher {
 public:
  MatchResult match(const ImageRGB&, const ImageRGB&) override {
    MatchResult m;
    m.inliers = m.matches = count;
    return m;
  }
  int count = 0;
};

}  // namespace qnav::test

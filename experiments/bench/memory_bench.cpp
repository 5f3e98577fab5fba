// Benchmarks of the semantic half (paper, "Environment Memory Graph Update"), with the stages
// of configs/methods/ours_greedy.yaml loaded through the registry as a pipeline loads them, on
// the bench apartment's recorded flight (RGB rendered once before timing), 1 thread:
//   detector/simulated                    one frame per iteration: the instance image (an
//       Embree render, 1 thread) and the noise model
//   encoder/color_histogram_observation   one frame per iteration (r^obs)
//   encoder/color_histogram_object        one frame and all its detections per iteration (r^obj)
//   memory/update                         one frame's add_observation + add_objects into a graph
//       that already holds 100 object and 200 observation nodes (copied before each iteration,
//       untimed; manual timing)
//   decision/whole                        one decision of the ours_greedy pipeline minus the
//       flight: perception of the frame (detector, three encoders, memory update, the ORB goal
//       match and shortcut trigger), node generation (frontier_viewpoints, object_viewpoints)
//       and memory_greedy selection, on the octomap of the flight so far (integration untimed,
//       as in the loop it belongs to the flight). The goal is 20 ms per decision; median_ms and
//       the per-part medians are counters. 40 iterations: one pass over the flight's 40 frames.
// The simulated detector reads ground truth; here it comes from the bench scene itself.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/core/utility.hpp>

#include "bench_scene.hpp"
#include "qnav/config/config.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/memory/memory_graph.hpp"
#include "qnav/memory/object_box.hpp"
#include "qnav/memory/perception.hpp"
#include "qnav/pipeline.hpp"
#include "qnav/plugin/registry.hpp"

using namespace qnav;
using namespace qnav::bench;

namespace {

using Clock = std::chrono::steady_clock;

const Config& method_config() {
  static const Config c = Config::load(std::string(QNAV_SOURCE_DIR) + "/configs/methods/ours_greedy.yaml");
  return c;
}

const Settings& method_settings() {
  static const Settings s = Settings::from_config(method_config());
  return s;
}

// The recorded flight with RGB, and the goal: the instance covering most of one frame, whose
// RGB is the goal image I_g (a view from inside the flight, so the ORB match fires on it).
struct View {
  Pose pose;
  ImageRGB rgb;
  DepthImage depth;
};
const std::vector<View>& views() {
  static const std::vector<View> out = [] {
    std::vector<View> v;
    for (const Frame& f : recorded_flight()) {
      View view;
      view.pose = f.pose;
      view.depth = f.depth;
      renderer().render(f.pose, camera(), &view.rgb, nullptr, nullptr);
      v.push_back(std::move(view));
    }
    return v;
  }();
  return out;
}
constexpr size_t kGoalView = 3;

// Ground truth of the bench scene for the simulated detector: instance images from a renderer
// of its own with one thread.
class BenchTruth final : public GroundTruth {
 public:
  BenchTruth()
      : objects_(scene().objects()),
        renderer_(std::make_shared<sim::TriMesh>(scene().mesh), scene().lights, one_thread()) {
    InstanceImage ids = instance_image(views()[kGoalView].pose);
    std::map<int, int> pixels;
    for (int id : ids.data)
      if (id >= 0) ++pixels[id];
    for (const auto& [id, n] : pixels)
      if (goal_ < 0 || n > pixels[goal_]) goal_ = id;
  }
  const std::vector<ObjectInstance>& instances() const override { return objects_; }
  int goal_instance() const override { return goal_; }
  int visible_pixels(int id, const Pose& pose) const override {
    const InstanceImage ids = instance_image(pose);
    return static_cast<int>(std::count(ids.data.begin(), ids.data.end(), id));
  }
  InstanceImage instance_image(const Pose& pose) const override {
    InstanceImage ids;
    renderer_.render(pose, camera(), nullptr, nullptr, &ids);
    return ids;
  }
  InstanceImage goal_instance_image() const override { return instance_image(views()[kGoalView].pose); }
  double clearance(const Eigen::Vector3d& p) const override { return renderer_.distance(p.cast<float>(), 10.0f); }
  std::vector<Eigen::Vector3d> optimal_path(const Eigen::Vector3d&) const override { return {}; }
  double success_yaw(const Eigen::Vector3d&) const override { return 0.0; }
  TopDownMap top_down_map() const override { return {}; }
  int min_visible_pixels() const override { return 150; }

 private:
  static sim::RenderOptions one_thread() {
    sim::RenderOptions o;
    o.threads = 1;
    return o;
  }
  std::vector<ObjectInstance> objects_;
  sim::Renderer renderer_;
  int goal_ = -1;
};

const BenchTruth& truth() {
  static const BenchTruth t;
  return t;
}

// The config's stage at `key` (e.g. "pipeline.detector"), created with the bench ground truth.
template <class StageT>
std::unique_ptr<StageT> make_stage(benchmark::State& state, const std::string& key) {
  try {
    return plugin_registry().create<StageT>(method_config().stage(key), method_settings(), &truth());
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return nullptr;
  }
}

// The ours_greedy pipeline minus environment, planner and stop: what one decision runs.
std::unique_ptr<Pipeline> decision_pipeline(benchmark::State& state) {
  auto p = std::make_unique<Pipeline>();
  p->settings = method_settings();
  p->occupancy_map = make_stage<OccupancyMap>(state, "pipeline.occupancy_map");
  p->detector = make_stage<Detector>(state, "pipeline.detector");
  p->observation_encoder = make_stage<ObservationEncoder>(state, "pipeline.observation_encoder");
  p->object_encoder = make_stage<ObjectEncoder>(state, "pipeline.object_encoder");
  p->label_encoder = make_stage<LabelEncoder>(state, "pipeline.label_encoder");
  p->feature_matcher = make_stage<FeatureMatcher>(state, "pipeline.feature_matcher");
  for (const char* name : {"frontier", "shortcut"})
    p->node_generators.emplace_back(name,
                                    make_stage<NodeGenerator>(state, std::string("pipeline.node_generators.") + name));
  p->selection_policy = make_stage<SelectionPolicy>(state, "pipeline.selection_policy");
  if (!p->occupancy_map || !p->detector || !p->observation_encoder || !p->object_encoder || !p->label_encoder ||
      !p->feature_matcher || !p->node_generators[0].second || !p->node_generators[1].second || !p->selection_policy)
    return nullptr;
  return p;
}

DetectorInput input_of(const View& v) {
  DetectorInput in;
  in.rgb = &v.rgb;
  in.depth = &v.depth;
  in.pose = &v.pose;
  return in;
}

void simulated_detector(benchmark::State& state) {
  auto detector = make_stage<Detector>(state, "pipeline.detector");
  if (!detector) return;
  detector->reset(0);
  views();
  size_t i = 0, boxes = 0;
  for (auto _ : state) boxes += detector->detect(input_of(views()[i++ % views().size()])).size();
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["boxes_per_frame"] = static_cast<double>(boxes) / static_cast<double>(state.iterations());
}
BENCHMARK(simulated_detector)->Name("detector/simulated")->Unit(benchmark::kMillisecond);

void histogram_observation(benchmark::State& state) {
  auto encoder = make_stage<ObservationEncoder>(state, "pipeline.observation_encoder");
  if (!encoder) return;
  views();
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(encoder->encode(views()[i++ % views().size()].rgb));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(histogram_observation)->Name("encoder/color_histogram_observation")->Unit(benchmark::kMicrosecond);

// Every frame's detections, made once by the config's detector.
const std::vector<std::vector<Detection>>& frame_detections(benchmark::State& state) {
  static std::vector<std::vector<Detection>> out;
  if (!out.empty()) return out;
  auto detector = make_stage<Detector>(state, "pipeline.detector");
  if (!detector) return out;
  detector->reset(0);
  for (const View& v : views()) out.push_back(detector->detect(input_of(v)));
  return out;
}

void histogram_object(benchmark::State& state) {
  auto encoder = make_stage<ObjectEncoder>(state, "pipeline.object_encoder");
  const auto& dets = frame_detections(state);
  if (!encoder || dets.empty()) return;
  size_t i = 0, objects = 0;
  for (auto _ : state) {
    const size_t k = i++ % views().size();
    objects += dets[k].size();
    benchmark::DoNotOptimize(encoder->encode(views()[k].rgb, dets[k]));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(objects));
  state.counters["objects_per_frame"] = static_cast<double>(objects) / static_cast<double>(state.iterations());
}
BENCHMARK(histogram_object)->Name("encoder/color_histogram_object")->Unit(benchmark::kMicrosecond);

// The context features of a frame's detections (four strips beside each box through the
// object encoder, memory.context_scale), the extra work the context test adds per frame.
void context_features(benchmark::State& state) {
  auto encoder = make_stage<ObjectEncoder>(state, "pipeline.object_encoder");
  const auto& dets = frame_detections(state);
  if (!encoder || dets.empty()) return;
  const double scale = method_settings().memory.context_scale;
  size_t i = 0, objects = 0;
  for (auto _ : state) {
    const size_t k = i++ % views().size();
    objects += dets[k].size();
    benchmark::DoNotOptimize(encode_contexts(*encoder, views()[k].rgb, dets[k], scale));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(objects));
  state.counters["objects_per_frame"] = static_cast<double>(objects) / static_cast<double>(state.iterations());
}
BENCHMARK(context_features)->Name("encoder/context_strips")->Unit(benchmark::kMicrosecond);

// One frame ready for the memory graph: its embedding and its detections' evidence (encoded,
// boxes back-projected), as Perception::observe hands them over.
struct FrameEvidence {
  std::vector<float> visual;
  std::vector<ObjectEvidence> objects;
};
std::vector<FrameEvidence> frame_evidence(benchmark::State& state) {
  auto obs_encoder = make_stage<ObservationEncoder>(state, "pipeline.observation_encoder");
  auto obj_encoder = make_stage<ObjectEncoder>(state, "pipeline.object_encoder");
  auto label_encoder = make_stage<LabelEncoder>(state, "pipeline.label_encoder");
  const auto& dets = frame_detections(state);
  std::vector<FrameEvidence> out;
  if (!obs_encoder || !obj_encoder || !label_encoder || dets.empty()) return out;
  const MemoryOptions& mo = method_settings().memory;
  for (size_t k = 0; k < views().size(); ++k) {
    const View& v = views()[k];
    FrameEvidence f;
    f.visual = obs_encoder->encode(v.rgb);
    std::vector<Detection> kept;
    for (const Detection& d : dets[k]) {
      const ObjectBoxEstimate box = estimate_object_box(d, v.depth, v.pose, camera(), mo);
      if (d.score < mo.min_detection_score || !box.valid || box.median_depth > mo.max_object_depth) continue;
      ObjectEvidence e;
      e.detection = d;
      e.box = box.box;
      e.semantic = label_encoder->encode(d.label);
      f.objects.push_back(std::move(e));
      kept.push_back(d);
    }
    const auto feats = obj_encoder->encode(v.rgb, kept);
    for (size_t j = 0; j < feats.size(); ++j) f.objects[j].visual = feats[j];
    out.push_back(std::move(f));
  }
  return out;
}

void memory_update(benchmark::State& state) {
  const std::vector<FrameEvidence> frames = frame_evidence(state);
  if (frames.empty()) return;
  // The filled graph: 200 observation nodes and 100 object nodes spread over a 100 m strip far
  // from the flight (2 m apart, so none merges with another), with the flight's features.
  MemoryGraph filled(method_settings().memory);
  for (int k = 0; k < 200; ++k) {
    const Pose far = Pose::from_position_yaw(Eigen::Vector3d(1000.0 + 2.0 * k, 0.0, 1.2), 0.0);
    const int obs = filled.add_observation(frames[k % frames.size()].visual, far, k);
    if (static_cast<int>(filled.objects().size()) >= 100) continue;
    for (const ObjectEvidence& e : frames[k % frames.size()].objects) {
      ObjectEvidence moved = e;
      moved.box = Eigen::AlignedBox3d(far.position + (e.box.min() - e.box.center()),
                                      far.position + (e.box.max() - e.box.center()));
      moved.box.translate(Eigen::Vector3d(0.0, 3.0 * static_cast<double>(filled.objects().size() % 3), 0.0));
      filled.add_objects({moved}, obs, k);
      if (static_cast<int>(filled.objects().size()) >= 100) break;
    }
  }
  size_t i = 0, objects = 0;
  for (auto _ : state) {
    MemoryGraph graph = filled;
    const size_t k = i++ % frames.size();
    const View& v = views()[k];
    const auto t0 = Clock::now();
    const int obs = graph.add_observation(frames[k].visual, v.pose, 1000);
    benchmark::DoNotOptimize(graph.add_objects(frames[k].objects, obs, 1000));
    state.SetIterationTime(std::chrono::duration<double>(Clock::now() - t0).count());
    objects += frames[k].objects.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["object_nodes"] = static_cast<double>(filled.objects().size());
  state.counters["observation_nodes"] = static_cast<double>(filled.observations().size());
  state.counters["objects_per_frame"] = static_cast<double>(objects) / static_cast<double>(state.iterations());
}
BENCHMARK(memory_update)->Name("memory/update")->UseManualTime()->Unit(benchmark::kMicrosecond);

// Decisions in flight order; map and memory start over with each pass, as an episode would.
void decision_whole(benchmark::State& state) {
  cv::setNumThreads(1);  // the ORB matcher
  auto p = decision_pipeline(state);
  if (!p) return;
  MemoryGraph memory(p->settings.memory);
  Perception perception(*p, memory);
  const ImageRGB& goal = views()[kGoalView].rgb;
  const CameraModel cam = p->settings.camera.model();
  std::vector<double> total, perceive, match, generate, select;
  size_t i = 0, nodes = 0, objects = 0, triggers = 0;
  for (auto _ : state) {
    state.PauseTiming();
    if (i % views().size() == 0) {
      p->occupancy_map->reset();
      for (auto& [name, gen] : p->node_generators) gen->reset();
      p->selection_policy->reset();
      perception.reset(goal, 0);
    }
    const int step = static_cast<int>(i % views().size());
    const View& v = views()[i++ % views().size()];
    p->occupancy_map->integrate(v.depth, v.pose, cam);
    Observation obs;
    obs.pose = v.pose;
    obs.rgb = v.rgb;
    obs.depth = v.depth;
    state.ResumeTiming();
    const auto t0 = Clock::now();
    FramePerception frame = perception.observe(obs, step);
    const auto t_match = Clock::now();
    perception.update_shortcuts(obs, frame);
    const auto t1 = Clock::now();
    NodeGenerationInput gin;
    gin.map = p->occupancy_map.get();
    gin.observation = &obs;
    gin.goal_image = &goal;
    gin.step = step;
    gin.objects = &perception.suspects();
    gin.memory = &memory;
    std::vector<ActionNode> offered;
    for (auto& [name, gen] : p->node_generators) {
      auto more = gen->generate(gin);
      offered.insert(offered.end(), more.begin(), more.end());
    }
    const auto t2 = Clock::now();
    SelectionInput sin;
    sin.nodes = &offered;
    sin.pose = obs.pose;
    sin.step = step;
    sin.memory = &memory;
    benchmark::DoNotOptimize(p->selection_policy->select(sin));
    const auto t3 = Clock::now();
    auto ms = [](Clock::time_point a, Clock::time_point b) {
      return std::chrono::duration<double, std::milli>(b - a).count();
    };
    perceive.push_back(ms(t0, t_match));
    match.push_back(ms(t_match, t1));
    generate.push_back(ms(t1, t2));
    select.push_back(ms(t2, t3));
    total.push_back(ms(t0, t3));
    nodes += offered.size();
    triggers += frame.shortcut_triggered ? 1 : 0;
    objects = std::max(objects, memory.objects().size());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["median_ms"] = median(total);
  state.counters["perception_ms"] = median(perceive);
  state.counters["matcher_ms"] = median(match);
  state.counters["generation_ms"] = median(generate);
  state.counters["selection_ms"] = median(select);
  state.counters["nodes"] = static_cast<double>(nodes) / static_cast<double>(state.iterations());
  state.counters["max_object_nodes"] = static_cast<double>(objects);
  state.counters["shortcut_triggers"] = static_cast<double>(triggers);
  state.counters["frames"] = static_cast<double>(views().size());
}
BENCHMARK(decision_whole)->Name("decision/whole")->Iterations(40)->Unit(benchmark::kMillisecond);

}  // namespace

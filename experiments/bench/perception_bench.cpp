// CenterNet benchmarks (plugins/centernet, the model scripts/models.sh installs), loaded
// through the registry as a pipeline loads them, 1 LibTorch thread (`threads: 1`):
//   detector/centernet/input:256, /320, /512    one 256x256 frame per iteration: inference,
//       decoding, NMS and depth masks
//   encoder/centernet_trunk                     one frame per iteration (inference + pooling)
//   encoder/centernet_roi                       one frame and its detections per iteration
//       (inference + RoI pooling; a frame without detections gets one centre box)
//   encoder/centernet_roi/cached                the same after the detector saw the frame:
//       the pooling alone, as in the pipeline, where the three stages share one inference
// Frames cycle over eight recorded views of the bench apartment, more than the model's frame
// cache holds, so every uncached iteration runs the network.
#include <benchmark/benchmark.h>

#include "bench_scene.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/detector.hpp"
#include "qnav/stages/encoders.hpp"

using namespace qnav;
using namespace qnav::bench;

namespace {

struct View {
  ImageRGB rgb;
  DepthImage depth;
};

// Eight views: the first two recorded poses of each of the first rooms, RGB and depth.
const std::vector<View>& views() {
  static const std::vector<View> out = [] {
    std::vector<View> v;
    const auto& frames = recorded_flight();
    for (size_t i = 0; i < frames.size() && v.size() < 8; i += 4) {
      View view;
      renderer().render(frames[i].pose, camera(), &view.rgb, &view.depth, nullptr);
      v.push_back(std::move(view));
    }
    return v;
  }();
  return out;
}

void centernet_detector(benchmark::State& state) {
  auto detector = make_stage<Detector>(
      state, "{type: centernet, threads: 1, input_size: " + std::to_string(state.range(0)) + "}", "pipeline.detector");
  if (!detector) return;
  views();  // render before timing
  size_t i = 0, boxes = 0;
  for (auto _ : state) {
    const View& v = views()[i++ % views().size()];
    DetectorInput in;
    in.rgb = &v.rgb;
    in.depth = &v.depth;
    boxes += detector->detect(in).size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["boxes_per_frame"] = static_cast<double>(boxes) / static_cast<double>(state.iterations());
}
BENCHMARK(centernet_detector)
    ->Name("detector/centernet")
    ->ArgName("input")
    ->Arg(256)
    ->Arg(320)
    ->Arg(512)
    ->Unit(benchmark::kMillisecond);

void centernet_trunk(benchmark::State& state) {
  auto encoder =
      make_stage<ObservationEncoder>(state, "{type: centernet_trunk, threads: 1}", "pipeline.observation_encoder");
  if (!encoder) return;
  views();
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(encoder->encode(views()[i++ % views().size()].rgb));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(centernet_trunk)->Name("encoder/centernet_trunk")->Unit(benchmark::kMillisecond);

// cached: the detector has just seen the frame (its inference is in the model's cache).
void centernet_roi(benchmark::State& state, bool cached) {
  auto detector = make_stage<Detector>(state, "{type: centernet, threads: 1}", "pipeline.detector");
  auto encoder = make_stage<ObjectEncoder>(state, "{type: centernet_roi, threads: 1}", "pipeline.object_encoder");
  if (!detector || !encoder) return;
  std::vector<std::vector<Detection>> detections;
  for (const View& v : views()) {
    DetectorInput in;
    in.rgb = &v.rgb;
    in.depth = &v.depth;
    detections.push_back(detector->detect(in));
    if (detections.back().empty()) {  // a frame without objects would skip the network
      Detection centre;
      centre.x0 = centre.y0 = 64;
      centre.x1 = centre.y1 = 192;
      detections.back().push_back(centre);
    }
  }
  size_t i = 0, objects = 0;
  for (auto _ : state) {
    const size_t k = cached ? views().size() - 1 : i++ % views().size();
    objects += detections[k].size();
    benchmark::DoNotOptimize(encoder->encode(views()[k].rgb, detections[k]));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["objects_per_frame"] = static_cast<double>(objects) / static_cast<double>(state.iterations());
}
BENCHMARK_CAPTURE(centernet_roi, uncached, false)->Name("encoder/centernet_roi")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(centernet_roi, cached, true)->Name("encoder/centernet_roi/cached")->Unit(benchmark::kMicrosecond);

}  // namespace

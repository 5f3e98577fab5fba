#pragma once
#include <algorithm>
// The scene every stage benchmark runs on: the first test apartment (seed 900000) with its
// renderer, and a recorded flight through it (frames rendered once, then replayed).
#include <benchmark/benchmark.h>

#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "qnav/config/settings.hpp"
#include "qnav/plugin/registry.hpp"

#include "qnav/sim/apartment_generator.hpp"
#include "qnav/sim/renderer.hpp"
#include "qnav/types/camera.hpp"
#include "qnav/types/image.hpp"
#include "qnav/types/pose.hpp"

namespace qnav::bench {

const sim::FurnitureCatalog& catalog();
const sim::Scene& scene();
const sim::Renderer& renderer();
CameraModel camera();  // the paper's 256x256, 90°x90° camera

struct Frame {
  Pose pose;
  DepthImage depth;
};
// A flight through every room: at a collision-free point near each room's centre at 1.2 m,
// eight frames turning 45° each; rooms in the order the floor plan lists them.
const std::vector<Frame>& recorded_flight();

// The build's plugin folder, loaded once for every benchmark.
PluginRegistry& plugin_registry();
// The paper's default settings (one object: GCC 12 fails with an internal error on a
// `Settings{}` temporary inside a function template).
const Settings& default_settings();

// A stage from an inline YAML map ("{type: orb}") at config key `key`; throws what the
// registry throws.
template <class StageT>
std::unique_ptr<StageT> make_stage(const std::string& yaml, const std::string& key) {
  StageConfig sc;
  sc.node = YAML::Load(yaml);
  sc.key_path = key;
  return plugin_registry().create<StageT>(sc, default_settings());
}
// The same, marking the benchmark failed (and returning null) instead of throwing.
template <class StageT>
std::unique_ptr<StageT> make_stage(benchmark::State& state, const std::string& yaml, const std::string& key) {
  try {
    return make_stage<StageT>(yaml, key);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return nullptr;
  }
}

// The median of per-call timings (the upper one of an even count): the statistic of the
// per-decision benchmarks' median_ms counters. 0 for none.
inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace qnav::bench

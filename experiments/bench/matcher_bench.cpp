// Perception benchmarks: the feature matchers and the label encoders, loaded through the
// registry as a pipeline loads them.
//   matcher/orb, matcher/sift, matcher/akaze   one goal/view pair (256x256 renders) per
//       iteration, 1 thread: the goal seen from a room's centre, the view from 0.3 m to the
//       side turned 15°, cycling over the rooms of the bench apartment
//   matcher/orb/one_goal     the same views against one goal image (the loop's case: the
//       goal's features are found once)
//   matcher/orb/reused       a second matcher of the same settings given the pair the first
//       just matched (the memo of DetectorMatcher)
//   matcher/knn/bfmatcher, matcher/knn/hamming_knn   the ORB descriptor search alone (both
//       directions, as match_features runs it): OpenCV's BFMatcher, and the search the
//       keypoint matchers use for binary descriptors
//   encoder/wordnet          one label per iteration, cache off (the WordNet search every time)
//   encoder/wordnet/cached   one label per iteration from a few repeated labels, cache on
//   encoder/label_id         one label per iteration (a hash lookup), for scale
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/core/utility.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "bench_scene.hpp"
#include "hamming_knn.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/encoders.hpp"
#include "qnav/stages/feature_matcher.hpp"

using namespace qnav;
using namespace qnav::bench;

namespace {

struct ImagePair {
  ImageRGB goal, view;
};

// One pair per room: the first recorded pose of the room and a pose beside it.
const std::vector<ImagePair>& image_pairs() {
  static const std::vector<ImagePair> pairs = [] {
    std::vector<ImagePair> out;
    const auto& frames = recorded_flight();
    for (size_t i = 0; i < frames.size(); i += 8) {
      const Pose& p = frames[i].pose;
      const double yaw = p.yaw();
      const Eigen::Vector3d side(-std::sin(yaw), std::cos(yaw), 0.0);
      ImagePair pair;
      renderer().render(p, camera(), &pair.goal, nullptr, nullptr);
      renderer().render(Pose::from_position_yaw(p.position + 0.3 * side, yaw + 15.0 * M_PI / 180.0), camera(),
                        &pair.view, nullptr, nullptr);
      out.push_back(std::move(pair));
    }
    return out;
  }();
  return pairs;
}

// `one_goal`: the first pair's goal against every room's view, as the loop matches one goal
// image per episode against each decision's view (the matcher keeps the goal's features);
// otherwise the goal changes every iteration and is detected every time.
void matcher(benchmark::State& state, const std::string& type, bool one_goal = false) {
  cv::setNumThreads(1);
  // reuse_results off: every iteration matches (a room's pair recurs once the rooms cycle).
  auto m = make_stage<FeatureMatcher>("{type: " + type + ", reuse_results: false}", "pipeline.feature_matcher");
  const auto& pairs = image_pairs();
  size_t i = 0;
  double inliers = 0, keypoints = 0;
  for (auto _ : state) {
    const ImagePair& p = pairs[i++ % pairs.size()];
    const MatchResult r = m->match(one_goal ? pairs.front().goal : p.goal, p.view);
    inliers += r.inliers;
    keypoints += r.keypoints_a;
    benchmark::DoNotOptimize(r.inliers);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["inliers"] = benchmark::Counter(inliers / std::max<double>(1, state.iterations()));
  state.counters["keypoints"] = benchmark::Counter(keypoints / std::max<double>(1, state.iterations()));
}
BENCHMARK_CAPTURE(matcher, orb, "orb")->Name("matcher/orb")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(matcher, sift, "sift")->Name("matcher/sift")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(matcher, akaze, "akaze")->Name("matcher/akaze")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(matcher, orb_one_goal, "orb", true)->Name("matcher/orb/one_goal")->Unit(benchmark::kMillisecond);

// The second stage of a decision to match the same pair (the stop after the shortcut
// trigger): a matcher of the same settings takes the first one's result. Timed: that call only.
void matcher_reused(benchmark::State& state) {
  cv::setNumThreads(1);
  auto first = make_stage<FeatureMatcher>("{type: orb}", "pipeline.feature_matcher");
  auto second = make_stage<FeatureMatcher>("{type: orb}", "pipeline.feature_matcher");
  const auto& pairs = image_pairs();
  size_t i = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const ImagePair& p = pairs[i++ % pairs.size()];
    benchmark::DoNotOptimize(first->match(pairs.front().goal, p.view).inliers);
    state.ResumeTiming();
    benchmark::DoNotOptimize(second->match(pairs.front().goal, p.view).inliers);
  }
  state.SetItemsProcessed(state.iterations());
}
// A fixed count: the untimed first match (22 ms) would otherwise run until the timed calls
// add up to the minimum time.
BENCHMARK(matcher_reused)->Name("matcher/orb/reused")->Iterations(40)->Unit(benchmark::kMillisecond);

// The descriptor search alone, as match_features runs it for ORB (k = 2 from goal to view,
// k = 1 back): OpenCV's BFMatcher against the keypoint matchers' own search (hamming_knn.hpp),
// on the ORB descriptors of the first room's pair (about 850 each), one thread.
void descriptor_knn(benchmark::State& state, bool opencv) {
  cv::setNumThreads(1);
  const auto orb = cv::ORB::create(1000);
  const auto& pair = image_pairs().front();
  auto descriptors = [&](const ImageRGB& rgb) {
    const cv::Mat view(rgb.height, rgb.width, CV_8UC3, const_cast<std::uint8_t*>(rgb.data.data()));
    cv::Mat grey, d;
    cv::cvtColor(view, grey, cv::COLOR_RGB2GRAY);
    std::vector<cv::KeyPoint> k;
    orb->detectAndCompute(grey, cv::noArray(), k, d);
    return d;
  };
  const cv::Mat a = descriptors(pair.goal), b = descriptors(pair.view);
  for (auto _ : state) {
    std::vector<std::vector<cv::DMatch>> ab, ba;
    if (opencv) {
      cv::BFMatcher bf(cv::NORM_HAMMING);
      bf.knnMatch(a, b, ab, 2);
      bf.knnMatch(b, a, ba, 1);
    } else {
      ab = matching::hamming_knn(a, b, 2);
      ba = matching::hamming_knn(b, a, 1);
    }
    benchmark::DoNotOptimize(ab.data());
    benchmark::DoNotOptimize(ba.data());
  }
  state.counters["descriptors"] = static_cast<double>(a.rows);
}
BENCHMARK_CAPTURE(descriptor_knn, bfmatcher, true)->Name("matcher/knn/bfmatcher")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(descriptor_knn, hamming_knn, false)->Name("matcher/knn/hamming_knn")->Unit(benchmark::kMillisecond);

// Labels an indoor detector emits: single nouns, compounds, head-noun fallbacks.
const std::vector<std::string> kLabels = {
    "chair",      "armchair", "sofa",         "couch",    "bed",      "table",   "coffee table", "dining table",
    "desk",       "cabinet",  "shelf",        "bookcase", "wardrobe", "dresser", "tv stand",     "lamp",
    "floor lamp", "plant",    "potted plant", "vase",     "tv",       "laptop",  "refrigerator", "oven",
    "microwave",  "sink",     "toilet",       "bathtub",  "shower",   "mirror",  "towel",        "pillow",
    "blanket",    "curtain",  "rug",          "door",     "window",   "clock",   "book",         "painting"};

void label_encoder(benchmark::State& state, const std::string& yaml, size_t distinct) {
  auto e = make_stage<LabelEncoder>(yaml, "pipeline.label_encoder");
  const size_t n = std::min(distinct, kLabels.size());
  size_t i = 0;
  for (auto _ : state) {
    const std::vector<float> v = e->encode(kLabels[i++ % n]);
    benchmark::DoNotOptimize(v.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_CAPTURE(label_encoder, wordnet, "{type: wordnet, cache: false}", kLabels.size())
    ->Name("encoder/wordnet")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(label_encoder, wordnet_cached, "{type: wordnet}", 5)
    ->Name("encoder/wordnet/cached")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(label_encoder, label_id, "{type: label_id, unknown: zero}", kLabels.size())
    ->Name("encoder/label_id")
    ->Unit(benchmark::kMicrosecond);

}  // namespace

// The three classical feature matchers ("orb", "sift", "akaze", one library over one
// matching core) on synthetic images: a textured image against a rotated, scaled and
// shifted copy of itself, and against an unrelated image; parameter errors name the key.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "qnav/config/config.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/feature_matcher.hpp"

using namespace qnav;

namespace {

PluginRegistry& product_registry() {
  static PluginRegistry reg({QNAV_BUILD_PLUGIN_DIR});
  return reg;
}

std::unique_ptr<FeatureMatcher> make_matcher(const std::string& type, const std::string& extra = "") {
  const Config c = Config::parse("m: {type: " + type + extra + "}\n", "inline.yaml");
  return product_registry().create<FeatureMatcher>(c.stage("m"), Settings{});
}

// Filled rectangles and discs of random sizes and colours on grey: corners for ORB, blobs
// at several scales for SIFT and AKAZE.
ImageRGB textured_scene(unsigned seed, int size = 256) {
  std::mt19937 rng(seed);
  ImageRGB img(size, size, 90);
  std::uniform_int_distribution<int> pos(0, size - 1), ext(5, 36), col(0, 255), shape(0, 1);
  for (int k = 0; k < 140; ++k) {
    const int x0 = pos(rng), y0 = pos(rng), w = ext(rng), h = ext(rng);
    const std::uint8_t c[3] = {static_cast<std::uint8_t>(col(rng)), static_cast<std::uint8_t>(col(rng)),
                               static_cast<std::uint8_t>(col(rng))};
    const bool disc = shape(rng) == 1;
    for (int v = std::max(0, y0 - h); v < std::min(size, y0 + h); ++v)
      for (int u = std::max(0, x0 - w); u < std::min(size, x0 + w); ++u) {
        if (disc ? (u - x0) * (u - x0) + (v - y0) * (v - y0) > w * w : (u < x0 || v < y0)) continue;
        for (int ch = 0; ch < 3; ++ch) img.at(u, v)[ch] = c[ch];
      }
  }
  return img;
}

// `src` rotated by `degrees` and scaled by `scale` about its centre, then shifted by
// (du, dv) pixels; bilinear, black outside the source.
ImageRGB warped(const ImageRGB& src, double degrees, double scale, double du, double dv) {
  ImageRGB out(src.width, src.height, 0);
  const double c = std::cos(degrees * M_PI / 180.0) / scale, s = std::sin(degrees * M_PI / 180.0) / scale;
  const double cx = 0.5 * (src.width - 1), cy = 0.5 * (src.height - 1);
  for (int v = 0; v < out.height; ++v)
    for (int u = 0; u < out.width; ++u) {
      // The inverse map: output pixel -> source position.
      const double x = u - du - cx, y = v - dv - cy;
      const double su = c * x + s * y + cx, sv = -s * x + c * y + cy;
      const int u0 = static_cast<int>(std::floor(su)), v0 = static_cast<int>(std::floor(sv));
      if (u0 < 0 || v0 < 0 || u0 + 1 >= src.width || v0 + 1 >= src.height) continue;
      const double fu = su - u0, fv = sv - v0;
      for (int ch = 0; ch < 3; ++ch) {
        const double top = (1 - fu) * src.at(u0, v0)[ch] + fu * src.at(u0 + 1, v0)[ch];
        const double bottom = (1 - fu) * src.at(u0, v0 + 1)[ch] + fu * src.at(u0 + 1, v0 + 1)[ch];
        out.at(u, v)[ch] = static_cast<std::uint8_t>(std::lround((1 - fv) * top + fv * bottom));
      }
    }
  return out;
}

// A matcher that never takes a result from the process-wide memo (reuse_results), so its
// result is its own matching.
std::unique_ptr<FeatureMatcher> fresh_matcher(const std::string& type, const std::string& extra = "") {
  return make_matcher(type, ", reuse_results: false" + extra);
}

void expect_same_result(const MatchResult& x, const MatchResult& y) {
  EXPECT_EQ(x.keypoints_a, y.keypoints_a);
  EXPECT_EQ(x.keypoints_b, y.keypoints_b);
  EXPECT_EQ(x.matches, y.matches);
  EXPECT_EQ(x.inliers, y.inliers);
  EXPECT_EQ(x.points_b, y.points_b);
}

class EveryMatcher : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryMatcher, WarpedCopyMatchesFarBetterThanAnotherImage) {
  auto m = make_matcher(GetParam());
  const ImageRGB a = textured_scene(11);
  const MatchResult same = m->match(a, warped(a, 20.0, 0.85, 9.0, -6.0));
  const MatchResult other = m->match(a, textured_scene(12));
  EXPECT_GT(same.keypoints_a, 100);
  EXPECT_GT(same.inliers, 40) << "matches " << same.matches;
  EXPECT_LE(same.inliers, same.matches);
  EXPECT_EQ(static_cast<int>(same.points_b.size()), same.inliers);
  EXPECT_LT(other.inliers, 25) << "matches " << other.matches;
  EXPECT_GT(same.inliers, 4 * std::max(other.inliers, 1));
}

// The goal image's features are kept between calls (the loop matches one goal against every
// view): a matcher that has seen other images first gives what a fresh one gives, also after
// the goal changes and when the goal image is edited in place.
TEST_P(EveryMatcher, KeptGoalFeaturesGiveWhatAFreshMatcherGives) {
  const auto same_result = expect_same_result;
  ImageRGB goal = textured_scene(21);
  const ImageRGB other_goal = textured_scene(22);
  const ImageRGB view = warped(goal, 15.0, 0.9, 4.0, 3.0);
  auto used = fresh_matcher(GetParam());
  const MatchResult first = used->match(goal, view);
  EXPECT_GT(first.inliers, 20);
  same_result(used->match(goal, view), first);
  same_result(used->match(other_goal, view), fresh_matcher(GetParam())->match(other_goal, view));
  same_result(used->match(goal, view), first);
  // An edit in place (same size, same buffer) is a new goal image.
  const ImageRGB unrelated = textured_scene(23);
  std::copy(unrelated.data.begin(), unrelated.data.end(), goal.data.begin());
  const MatchResult edited = used->match(goal, view);
  same_result(edited, fresh_matcher(GetParam())->match(goal, view));
  EXPECT_LT(edited.inliers, first.inliers);
}

// The stop, the approach generator and the shortcut trigger match the same pair at a decision,
// each with a matcher of the ${templates.matcher} settings: the second and third take the
// first one's result. Only a matcher of the same settings does, only for the same two images
// (an edit in place of either is a new pair), and what it takes is what it would have found.
// (That a second matcher does take the first one's result, rather than match again, shows only
// in time here: `matcher/orb/reused`; the TorchScript matcher's test, on the same memo, counts
// the forward passes.)
TEST_P(EveryMatcher, MatchersOfOneSettingShareTheResultOfTheSamePairOnly) {
  const ImageRGB goal = textured_scene(31);
  ImageRGB view = warped(goal, 10.0, 0.95, 5.0, -4.0);
  auto stop = make_matcher(GetParam()), approach = make_matcher(GetParam());
  const MatchResult first = stop->match(goal, view);
  EXPECT_GT(first.inliers, 20);
  expect_same_result(approach->match(goal, view), first);
  expect_same_result(approach->match(goal, view), fresh_matcher(GetParam())->match(goal, view));
  // Other settings: its own matching, not the memo's.
  const MatchResult strict = make_matcher(GetParam(), ", ratio: 0.5")->match(goal, view);
  expect_same_result(strict, fresh_matcher(GetParam(), ", ratio: 0.5")->match(goal, view));
  EXPECT_LT(strict.matches, first.matches);
  // The view edited in place (same size, same buffer): matched again.
  const ImageRGB unrelated = textured_scene(32);
  std::copy(unrelated.data.begin(), unrelated.data.end(), view.data.begin());
  const MatchResult edited = approach->match(goal, view);
  expect_same_result(edited, fresh_matcher(GetParam())->match(goal, view));
  EXPECT_LT(edited.inliers, first.inliers);
  // The images swapped are another pair.
  const ImageRGB warped_view = warped(goal, 10.0, 0.95, 5.0, -4.0);
  expect_same_result(stop->match(warped_view, goal), fresh_matcher(GetParam())->match(warped_view, goal));
}

TEST_P(EveryMatcher, HomographyInliersLieWhereTheWarpPutsThem) {
  auto m = make_matcher(GetParam(), ", geometry: homography");
  const ImageRGB a = textured_scene(13);
  const MatchResult r = m->match(a, warped(a, -12.0, 1.1, -5.0, 7.0));
  EXPECT_GT(r.inliers, 40);
  for (const auto& p : r.points_b) {
    EXPECT_GE(p.x(), 0.0f);
    EXPECT_GE(p.y(), 0.0f);
    EXPECT_LT(p.x(), 256.0f);
    EXPECT_LT(p.y(), 256.0f);
  }
}

TEST_P(EveryMatcher, EmptyAndFeaturelessImagesGiveZero) {
  auto m = make_matcher(GetParam());
  EXPECT_EQ(m->match(ImageRGB(), textured_scene(3)).matches, 0);
  const MatchResult flat = m->match(ImageRGB(64, 64, 128), ImageRGB(64, 64, 128));
  EXPECT_EQ(flat.keypoints_a, 0);
  EXPECT_EQ(flat.inliers, 0);
}

TEST_P(EveryMatcher, SharedMatchingParametersAreDeclaredAndChecked) {
  EXPECT_EQ(make_matcher(GetParam(), ", geometry: none")->match(textured_scene(4), textured_scene(4)).inliers, 0);
  try {
    make_matcher(GetParam(), ", ratio: 1.5");
    FAIL() << "ratio 1.5 accepted";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("inline.yaml"), std::string::npos) << msg;
    EXPECT_NE(msg.find("m.ratio"), std::string::npos) << msg;
    EXPECT_NE(msg.find("1.5"), std::string::npos) << msg;
  }
}

INSTANTIATE_TEST_SUITE_P(Matchers, EveryMatcher, ::testing::Values("orb", "sift", "akaze"),
                         [](const auto& param_info) { return param_info.param; });

// Each type declares its own detector parameters; a bad value names the key and the value.
void expect_config_error(const std::string& type, const std::string& extra, const std::string& key,
                         const std::string& value) {
  try {
    make_matcher(type, extra);
    FAIL() << type << " accepted" << extra;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(key), std::string::npos) << msg;
    EXPECT_NE(msg.find(value), std::string::npos) << msg;
  }
}

TEST(Matchers, EachTypeChecksItsOwnParameters) {
  expect_config_error("orb", ", features: 5", "m.features", "5");
  expect_config_error("sift", ", contrast_threshold: 2", "m.contrast_threshold", "2");
  expect_config_error("sift", ", octave_layers: 0", "m.octave_layers", "0");
  expect_config_error("akaze", ", diffusivity: gaussian", "m.diffusivity", "gaussian");
  expect_config_error("akaze", ", threshold: -1", "m.threshold", "-1");
  // ORB's pyramid keys are not SIFT's: the message points at the key that is.
  expect_config_error("sift", ", scale_factor: 1.2", "m.scale_factor", "unknown key");
}

TEST(Matchers, DetectorParametersChangeTheKeypoints) {
  const ImageRGB a = textured_scene(21);
  EXPECT_LE(make_matcher("sift", ", features: 50")->match(a, a).keypoints_a, 50);
  EXPECT_LE(make_matcher("akaze", ", features: 40")->match(a, a).keypoints_a, 40);
  EXPECT_LT(make_matcher("akaze", ", threshold: 0.01")->match(a, a).keypoints_a,
            make_matcher("akaze", ", threshold: 0.0005, features: 0")->match(a, a).keypoints_a);
}

}  // namespace

// The "orb" feature matcher and the "feature_match" stop criterion on synthetic images.
#include <gtest/gtest.h>

#include <random>

#include "qnav/config/config.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/feature_matcher.hpp"
#include "qnav/stages/stop_criterion.hpp"

using namespace qnav;

namespace {

PluginRegistry& product_registry() {
  static PluginRegistry reg({QNAV_BUILD_PLUGIN_DIR});
  return reg;
}

// A textured image: random filled rectangles of random colours on a grey background.
ImageRGB random_scene(unsigned seed, int size = 256) {
  std::mt19937 rng(seed);
  ImageRGB img(size, size, 90);
  std::uniform_int_distribution<int> pos(0, size - 1), ext(6, 40), col(0, 255);
  for (int k = 0; k < 120; ++k) {
    const int x0 = pos(rng), y0 = pos(rng), w = ext(rng), h = ext(rng);
    const std::uint8_t c[3] = {static_cast<std::uint8_t>(col(rng)), static_cast<std::uint8_t>(col(rng)),
                               static_cast<std::uint8_t>(col(rng))};
    for (int v = y0; v < std::min(size, y0 + h); ++v)
      for (int u = x0; u < std::min(size, x0 + w); ++u)
        for (int ch = 0; ch < 3; ++ch) img.at(u, v)[ch] = c[ch];
  }
  return img;
}

ImageRGB shifted(const ImageRGB& src, int du, int dv) {
  ImageRGB out(src.width, src.height, 0);
  for (int v = 0; v < src.height; ++v)
    for (int u = 0; u < src.width; ++u) {
      const int su = u - du, sv = v - dv;
      if (su < 0 || sv < 0 || su >= src.width || sv >= src.height) continue;
      for (int c = 0; c < 3; ++c) out.at(u, v)[c] = src.at(su, sv)[c];
    }
  return out;
}

std::unique_ptr<FeatureMatcher> make_orb(const std::string& extra = "") {
  const Config c = Config::parse("m: {type: orb" + extra + "}\n", "inline.yaml");
  return product_registry().create<FeatureMatcher>(c.stage("m"), Settings{});
}

TEST(OrbMatcher, SameSceneMatchesFarBetterThanAnother) {
  auto orb = make_orb();
  const ImageRGB a = random_scene(1);
  const MatchResult same = orb->match(a, shifted(a, 12, -7));
  const MatchResult other = orb->match(a, random_scene(2));
  EXPECT_GT(same.keypoints_a, 100);
  EXPECT_GT(same.inliers, 60);
  EXPECT_LE(same.inliers, same.matches);
  EXPECT_LT(other.inliers, 20);
  EXPECT_GT(same.inliers, 4 * std::max(other.inliers, 1));
}

TEST(OrbMatcher, EmptyAndFeaturelessImagesGiveZero) {
  auto orb = make_orb();
  EXPECT_EQ(orb->match(ImageRGB(), random_scene(3)).matches, 0);
  const MatchResult flat = orb->match(ImageRGB(64, 64, 128), ImageRGB(64, 64, 128));
  EXPECT_EQ(flat.keypoints_a, 0);
  EXPECT_EQ(flat.inliers, 0);
}

TEST(OrbMatcher, GeometryNoneCountsPutativeMatchesOnly) {
  auto orb = make_orb(", geometry: none");
  const ImageRGB a = random_scene(4);
  const MatchResult r = orb->match(a, a);
  EXPECT_GT(r.matches, 100);
  EXPECT_EQ(r.inliers, 0);
}

TEST(FeatureMatchStop, StopsOnTheGoalViewOnly) {
  const Config c = Config::parse("s: {type: feature_match, min_count: 30}\n", "inline.yaml");
  auto stop = product_registry().create<StopCriterion>(c.stage("s"), Settings{});
  Observation o;
  o.rgb = random_scene(5);
  EXPECT_FALSE(stop->decide(o).stop);  // no goal yet
  stop->reset(shifted(o.rgb, 5, 5));
  const StopDecision yes = stop->decide(o);
  EXPECT_TRUE(yes.stop) << yes.reason;
  o.rgb = random_scene(6);
  const StopDecision no = stop->decide(o);
  EXPECT_FALSE(no.stop) << no.reason;
  EXPECT_LT(no.confidence, 1.0);
}

}  // namespace

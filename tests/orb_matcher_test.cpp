// The "orb" feature matcher, the "feature_match" stop criterion and the "match_approach" node
// generator on synthetic images.
#include <gtest/gtest.h>

#include <random>

#include "qnav/config/config.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/feature_matcher.hpp"
#include "qnav/stages/node_generator.hpp"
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


// The view matches the goal image with the surface `depth` metres ahead, seen from `at` looking
// along `yaw`.
Observation matching_view(const ImageRGB& goal, const Eigen::Vector3d& at, double yaw, float depth) {
  Observation o;
  o.rgb = shifted(goal, 4, 3);
  o.depth = DepthImage(o.rgb.width, o.rgb.height, depth);
  o.pose.position = at;
  o.pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return o;
}

TEST(MatchApproach, AnApproachAlreadyFlownIsNotOfferedAgain) {
  const ImageRGB goal = random_scene(7);
  auto make = [](const std::string& extra) {
    const Config c = Config::parse("g: {type: match_approach" + extra + "}\n", "inline.yaml");
    return product_registry().create<NodeGenerator>(c.stage("g"), Settings{});
  };
  auto gen = make("");
  NodeGenerationInput in;
  in.goal_image = &goal;
  // From the start the matched surface is 3 m ahead: one shortcut node 1 m in front of it.
  const Observation start = matching_view(goal, {0.0, 0.0, 1.2}, 0.0, 3.0f);
  in.observation = &start;
  const std::vector<ActionNode> first = gen->generate(in);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].kind, ActionNode::Kind::shortcut);
  EXPECT_NEAR(first[0].viewpoint.position.x(), 2.0, 0.3);
  // The drone flew there and the episode went on (the stop did not hold): the node would put
  // it where it stands, so it is not offered.
  const Observation there = matching_view(goal, first[0].viewpoint.position, first[0].viewpoint.yaw, 1.0f);
  in.observation = &there;
  EXPECT_TRUE(gen->generate(in).empty());
  // Back at the start the same view gives the same node: already flown, still not offered.
  in.observation = &start;
  EXPECT_TRUE(gen->generate(in).empty());
  // A new episode forgets it; reached_distance 0 offers it whatever was flown.
  gen->reset();
  EXPECT_EQ(gen->generate(in).size(), 1u);
  auto always = make(", reached_distance: 0");
  in.observation = &there;
  EXPECT_EQ(always->generate(in).size(), 1u);
}

}  // namespace

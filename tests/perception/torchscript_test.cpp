// The `torchscript` detector and feature matcher (plugins/torchscript_detector,
// plugins/torchscript_matcher) on small TorchScript models this test writes itself: modules
// defined from TorchScript source (torch::jit::Module::define) and saved into a temp folder,
// then loaded through the plugin registry as a user's exports would be. They check the
// contract of docs/torchscript.md: boxes back in frame pixels after resizing, normalisation
// and channel order, label names, masks (the model's, else from depth), the score threshold,
// matches and RANSAC inliers on an image and its shifted copy, and every error message.
#include <gtest/gtest.h>
#include <torch/script.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/detector.hpp"
#include "qnav/stages/feature_matcher.hpp"
#include "test_util.hpp"

namespace qnav {
namespace {

namespace fs = std::filesystem;

// ---- models, as TorchScript source ----

// Finds the bright square (any channel above 0.5): its box in input pixels, score 0.9, label
// 0 when it is mostly red and 1 otherwise, and the bright pixels as its mask.
const char* const kSquareDetector = R"JIT(
def forward(self, x):
    img = x[0]
    bright = img.amax(0) > 0.5
    idx = torch.nonzero(bright)
    y0 = idx[:, 0].min()
    y1 = idx[:, 0].max() + 1
    x0 = idx[:, 1].min()
    x1 = idx[:, 1].max() + 1
    boxes = torch.stack([x0, y0, x1, y1]).float().view(1, 4)
    red = bool(img[0][bright].mean() > img[1][bright].mean())
    labels = torch.tensor([0]) if red else torch.tensor([1])
    return boxes, torch.tensor([0.9]), labels, bright.float().unsqueeze(0)
)JIT";

// The same without masks, so the plugin makes them from depth.
const char* const kSquareDetectorNoMasks = R"JIT(
def forward(self, x):
    bright = x[0].amax(0) > 0.5
    idx = torch.nonzero(bright)
    boxes = torch.stack([idx[:, 1].min(), idx[:, 0].min(), idx[:, 1].max() + 1, idx[:, 0].max() + 1])
    return [boxes.float().view(1, 4), torch.tensor([0.9]), torch.tensor([0])]
)JIT";

// Three whole-input boxes whose scores are the input's top-left R, G and B values, as a dict:
// it shows the input size, the normalisation and the channel order.
const char* const kProbeDetector = R"JIT(
def forward(self, x):
    w = float(x.size(3))
    h = float(x.size(2))
    boxes = torch.tensor([[0.0, 0.0, w, h], [0.0, 0.0, w, h], [0.0, 0.0, w, h]])
    return {"boxes": boxes, "scores": x[0, :, 0, 0], "labels": torch.tensor([0, 1, 2])}
)JIT";

// Keypoints at the four corners of every bright square (top-left, top-right, bottom-left,
// bottom-right), each described by its square's colour and a one-hot of the corner's kind.
const char* const kCornerExtractor = R"JIT(
def forward(self, x):
    img = x[0]
    b = img.amax(0) > 0.5
    left = torch.zeros_like(b)
    left[:, 1:] = b[:, :-1]
    right = torch.zeros_like(b)
    right[:, :-1] = b[:, 1:]
    up = torch.zeros_like(b)
    up[1:, :] = b[:-1, :]
    down = torch.zeros_like(b)
    down[:-1, :] = b[1:, :]
    corners = [b & torch.logical_not(left) & torch.logical_not(up),
               b & torch.logical_not(right) & torch.logical_not(up),
               b & torch.logical_not(left) & torch.logical_not(down),
               b & torch.logical_not(right) & torch.logical_not(down)]
    kpts = [torch.zeros(0, 2)]
    descs = [torch.zeros(0, 7)]
    for k in range(4):
        idx = torch.nonzero(corners[k])
        kpts.append(idx.flip([1]).float())
        colour = img.permute(1, 2, 0)[idx[:, 0], idx[:, 1]]
        kind = torch.zeros(idx.size(0), 4)
        kind[:, k] = 1.0
        descs.append(torch.cat([colour, kind], 1))
    return torch.cat(kpts, 0), torch.cat(descs, 0)
)JIT";

// One keypoint per input channel, as a dict: shows whether the image came in grey or RGB.
const char* const kChannelExtractor = R"JIT(
def forward(self, x):
    c = x.size(1)
    return {"keypoints": torch.zeros(c, 2), "descriptors": torch.eye(c)}
)JIT";

// Pairs keypoints whose descriptors are equal.
const char* const kEqualMatcher = R"JIT(
def forward(self, k0, d0, k1, d1):
    return torch.nonzero((d0.unsqueeze(1) - d1.unsqueeze(0)).abs().sum(2) < 0.0001)
)JIT";

// The same with image sizes and scores: score 1 when both sizes are (96, 64) as (width,
// height), else 0; matches of blue corners (descriptor channel 2) score 0.2.
const char* const kSizedScoringMatcher = R"JIT(
def forward(self, k0, d0, k1, d1, size0, size1):
    m = torch.nonzero((d0.unsqueeze(1) - d1.unsqueeze(0)).abs().sum(2) < 0.0001)
    sized = bool(size0[0] == 96) and bool(size0[1] == 64) and bool(size1[0] == 96) and bool(size1[1] == 64)
    s = torch.ones(m.size(0)) if sized else torch.zeros(m.size(0))
    s = torch.where(d0[m[:, 0], 2] > 0.5, s * 0.2, s)
    return {"matches": m, "scores": s}
)JIT";

// ---- images ----

struct Square {
  int x0, y0, x1, y1;  // [x0, x1) x [y0, y1)
  std::uint8_t r, g, b;
};

ImageRGB image_with(int width, int height, const std::vector<Square>& squares) {
  ImageRGB img(width, height, 20);
  for (const Square& s : squares)
    for (int v = s.y0; v < s.y1; ++v)
      for (int u = s.x0; u < s.x1; ++u) {
        std::uint8_t* p = img.at(u, v);
        p[0] = s.r;
        p[1] = s.g;
        p[2] = s.b;
      }
  return img;
}

Square shifted(Square s, int dx, int dy) {
  s.x0 += dx;
  s.x1 += dx;
  s.y0 += dy;
  s.y1 += dy;
  return s;
}

// The corner pixels the corner extractor finds, in its order within one square.
std::vector<Eigen::Vector2f> corners(const Square& s) {
  return {{float(s.x0), float(s.y0)}, {float(s.x1 - 1), float(s.y0)}, {float(s.x0), float(s.y1 - 1)},
          {float(s.x1 - 1), float(s.y1 - 1)}};
}

bool contains(const std::vector<Eigen::Vector2f>& points, const Eigen::Vector2f& p) {
  for (const auto& q : points)
    if ((q - p).norm() < 1e-3f) return true;
  return false;
}

// ---- fixture ----

class TorchScriptPlugins : public ::testing::Test {
 protected:
  // Saves a module defined by `source` as dir/name.ts.
  std::string save_model(const std::string& name, const std::string& source) {
    torch::jit::Module m("__torch__.qnav_test." + name);
    m.define(source);
    const fs::path file = dir_.path() / (name + ".ts");
    m.save(file.string());
    return file.string();
  }

  YAML::Node config(const std::string& type) {
    YAML::Node node;
    node["type"] = type;
    return node;
  }

  template <class StageT>
  std::unique_ptr<StageT> make(const YAML::Node& node, const std::string& slot) {
    StageConfig sc;
    sc.node = node;
    sc.key_path = "pipeline." + slot;
    return registry_.create<StageT>(sc, settings_);
  }
  std::unique_ptr<Detector> detector(const YAML::Node& node) { return make<Detector>(node, "detector"); }
  std::unique_ptr<FeatureMatcher> matcher(const YAML::Node& node) {
    return make<FeatureMatcher>(node, "feature_matcher");
  }

  // The message of the qnav::Error that `f` throws ("" and a test failure if none).
  template <class F>
  std::string error_of(F&& f) {
    try {
      f();
    } catch (const Error& e) {
      return e.what();
    }
    ADD_FAILURE() << "no qnav::Error";
    return "";
  }

  test::TempDir dir_;
  const Settings settings_;
  PluginRegistry registry_{std::vector<fs::path>{fs::path(QNAV_BUILD_PLUGIN_DIR)}};
};

#define EXPECT_HAS(text, part) EXPECT_NE((text).find(part), std::string::npos) << (text)

// ---- detector ----

TEST_F(TorchScriptPlugins, DetectorBoxesComeBackInFramePixelsWithLabelNamesAndMasks) {
  YAML::Node node = config("torchscript");
  node["model"] = save_model("square", kSquareDetector);
  node["labels"] = std::vector<std::string>{"red thing", "green thing"};
  // 192 x 96 frames into a 64 x 64 input: x scaled by 3, y by 1.5, both exactly.
  node["input_size"] = 64;
  auto det = detector(node);
  const Square red{48, 24, 108, 60, 230, 30, 30};
  const ImageRGB frame = image_with(192, 96, {red});
  DetectorInput in;
  in.rgb = &frame;
  const auto dets = det->detect(in);
  ASSERT_EQ(dets.size(), 1u);
  const Detection& d = dets[0];
  EXPECT_NEAR(d.x0, 48, 1.0);
  EXPECT_NEAR(d.y0, 24, 1.0);
  EXPECT_NEAR(d.x1, 108, 1.0);
  EXPECT_NEAR(d.y1, 60, 1.0);
  EXPECT_EQ(d.label, "red thing");
  EXPECT_EQ(d.label_id, 0);
  EXPECT_FLOAT_EQ(d.score, 0.9f);
  // The model's 64 x 64 mask, resized to the frame: the square and (nearly) nothing else.
  ASSERT_EQ(d.mask.width, 192);
  ASSERT_EQ(d.mask.height, 96);
  int inside = 0, outside = 0;
  for (int v = 0; v < 96; ++v)
    for (int u = 0; u < 192; ++u) {
      const bool on = *d.mask.at(u, v) != 0;
      const bool in_square = u >= red.x0 && u < red.x1 && v >= red.y0 && v < red.y1;
      inside += on && in_square;
      outside += on && !in_square;
    }
  const int area = (red.x1 - red.x0) * (red.y1 - red.y0);
  EXPECT_GT(inside, 0.9 * area);
  EXPECT_LT(outside, 0.05 * area);

  // At the frame's own size (input_size 0) the box is the square exactly; names from a file.
  YAML::Node at_frame = config("torchscript");
  at_frame["model"] = node["model"];
  at_frame["labels_file"] = dir_.write("labels.txt", "red thing\ngreen thing\n").string();
  const Square green{10, 30, 40, 50, 20, 220, 40};
  const ImageRGB frame2 = image_with(100, 70, {green});
  in.rgb = &frame2;
  const auto dets2 = detector(at_frame)->detect(in);
  ASSERT_EQ(dets2.size(), 1u);
  EXPECT_FLOAT_EQ(dets2[0].x0, 10);
  EXPECT_FLOAT_EQ(dets2[0].y0, 30);
  EXPECT_FLOAT_EQ(dets2[0].x1, 40);
  EXPECT_FLOAT_EQ(dets2[0].y1, 50);
  EXPECT_EQ(dets2[0].label, "green thing");
  EXPECT_EQ(dets2[0].label_id, 1);
}

TEST_F(TorchScriptPlugins, DetectorNormalisesRgbAndAppliesTheScoreThreshold) {
  YAML::Node node = config("torchscript");
  node["model"] = save_model("probe", kProbeDetector);
  node["labels"] = std::vector<std::string>{"r", "g", "b"};
  node["input_size"] = 32;
  node["mean"] = std::vector<double>{0.1, 0.2, 0.3};
  node["std"] = std::vector<double>{0.5, 0.5, 1.0};
  node["score_threshold"] = 0.3;
  auto det = detector(node);
  ImageRGB frame(100, 50);
  for (size_t i = 0; i < frame.data.size(); i += 3) {
    frame.data[i] = 51;       // 0.2 after scale 1/255, (0.2 - 0.1) / 0.5 = 0.2
    frame.data[i + 1] = 102;  // 0.4, (0.4 - 0.2) / 0.5 = 0.4
    frame.data[i + 2] = 204;  // 0.8, (0.8 - 0.3) / 1.0 = 0.5
  }
  DetectorInput in;
  in.rgb = &frame;
  const auto dets = det->detect(in);
  // R's 0.2 is under the threshold of 0.3.
  ASSERT_EQ(dets.size(), 2u);
  EXPECT_EQ(dets[0].label, "g");
  EXPECT_NEAR(dets[0].score, 0.4, 1e-5);
  EXPECT_EQ(dets[1].label, "b");
  EXPECT_NEAR(dets[1].score, 0.5, 1e-5);
  // The whole 32 x 32 input is the whole 100 x 50 frame.
  for (const auto& d : dets) {
    EXPECT_FLOAT_EQ(d.x0, 0);
    EXPECT_FLOAT_EQ(d.y0, 0);
    EXPECT_FLOAT_EQ(d.x1, 100);
    EXPECT_FLOAT_EQ(d.y1, 50);
    EXPECT_TRUE(d.mask.empty());  // no masks and no depth
  }
}

TEST_F(TorchScriptPlugins, DetectorWithoutMasksUsesDepthAndTheBoxOnlyForTheGoalImage) {
  YAML::Node node = config("torchscript");
  node["model"] = save_model("square_no_masks", kSquareDetectorNoMasks);
  node["labels"] = std::vector<std::string>{"thing"};
  auto det = detector(node);
  const Square s{20, 10, 50, 30, 240, 240, 240};
  const ImageRGB frame = image_with(80, 60, {s});
  DepthImage depth(80, 60, 5.0f);
  for (int v = s.y0; v < s.y1; ++v)
    for (int u = s.x0; u < s.x1; ++u) *depth.at(u, v) = 2.0f;
  DetectorInput in;
  in.rgb = &frame;
  in.depth = &depth;
  const auto dets = det->detect(in);
  ASSERT_EQ(dets.size(), 1u);
  ASSERT_EQ(dets[0].mask.width, 80);
  int on = 0;
  for (auto p : dets[0].mask.data) on += p != 0;
  EXPECT_EQ(on, (s.x1 - s.x0) * (s.y1 - s.y0));
  DetectorInput goal;
  goal.rgb = &frame;
  goal.goal_image = true;
  const auto goal_dets = det->detect(goal);
  ASSERT_EQ(goal_dets.size(), 1u);
  EXPECT_TRUE(goal_dets[0].mask.empty());
}

TEST_F(TorchScriptPlugins, DetectorErrorsNameTheFileTheOutputAndTheContract) {
  const ImageRGB frame = image_with(40, 40, {{5, 5, 20, 20, 250, 250, 250}});
  DetectorInput in;
  in.rgb = &frame;
  auto with_model = [&](const std::string& model) {
    YAML::Node node = config("torchscript");
    node["model"] = model;
    node["labels"] = std::vector<std::string>{"a", "b"};
    return node;
  };

  const std::string missing = (dir_.path() / "missing.ts").string();
  std::string msg = error_of([&] { detector(with_model(missing)); });
  EXPECT_HAS(msg, "pipeline.detector.model");
  EXPECT_HAS(msg, missing);
  EXPECT_HAS(msg, "no such file");

  const std::string text = dir_.write("not_a_model.ts", "def forward(self, x): return x\n").string();
  msg = error_of([&] { detector(with_model(text)); });
  EXPECT_HAS(msg, "pipeline.detector.model");
  EXPECT_HAS(msg, text);
  EXPECT_HAS(msg, "is not a TorchScript file");
  EXPECT_HAS(msg, "torch::jit::load");

  YAML::Node no_labels = config("torchscript");
  no_labels["model"] = save_model("square_for_labels", kSquareDetector);
  msg = error_of([&] { detector(no_labels); });
  EXPECT_HAS(msg, "pipeline.detector: set exactly one of labels");
  no_labels["labels_file"] = dir_.write("gappy.txt", "a\n\nc\n").string();
  msg = error_of([&] { detector(no_labels); });
  EXPECT_HAS(msg, "pipeline.detector.labels_file");
  EXPECT_HAS(msg, "line 2 is empty");

  YAML::Node two_means = with_model(no_labels["model"].as<std::string>());
  two_means["mean"] = std::vector<double>{0.1, 0.2};
  msg = error_of([&] { detector(two_means); });
  EXPECT_HAS(msg, "pipeline.detector.mean: [0.1, 0.2] has 2 values");

  struct Case {
    std::string name, source;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {"three_columns",
       "def forward(self, x):\n    return torch.zeros(1, 3), torch.ones(1), torch.tensor([0])\n",
       {"output 'boxes' is a Float tensor [1, 3]", "[N, 4] float"}},
      {"one_tensor", "def forward(self, x):\n    return torch.zeros(1, 4)\n",
       {"returned a Float tensor [1, 4]", "a tuple (boxes [N, 4], scores [N], labels [N][, masks"}},
      {"float_labels",
       "def forward(self, x):\n    return torch.zeros(1, 4), torch.ones(1), torch.zeros(1)\n",
       {"output 'labels' is a Float tensor [1]", "[N] int64"}},
      {"short_scores",
       "def forward(self, x):\n    return torch.zeros(2, 4), torch.ones(1), torch.tensor([0, 0])\n",
       {"output 'scores' is a Float tensor [1]", "N = 2"}},
      {"dict_without_labels",
       "def forward(self, x):\n    return {'boxes': torch.zeros(1, 4), 'scores': torch.ones(1)}\n",
       {"returned a dict without 'labels' (keys: 'boxes', 'scores')"}},
      {"label_outside",
       "def forward(self, x):\n    return torch.zeros(1, 4), torch.ones(1), torch.tensor([5])\n",
       {"output 'labels' row 0 is class 5, outside the 2 names of labels (0 to 1)"}},
      {"logit_scores",
       "def forward(self, x):\n    return torch.zeros(1, 4), torch.tensor([3.5]), torch.tensor([0])\n",
       {"output 'scores' row 0 is 3.5;", "in [0, 1]"}},
      {"centre_size",
       "def forward(self, x):\n    return torch.tensor([[20.0, 20.0, 10.0, 10.0]]), torch.ones(1), torch.tensor([0])\n",
       {"output 'boxes' row 0 is (20, 20, 10, 10)", "x1 < x0", "not centre and size"}},
  };
  for (const Case& c : cases) {
    const std::string file = save_model(c.name, c.source);
    auto det = detector(with_model(file));
    msg = error_of([&] { det->detect(in); });
    EXPECT_HAS(msg, "pipeline.detector: model '" + file + "'");
    for (const auto& part : c.expected) EXPECT_HAS(msg, part) << " (" << c.name << ")";
  }
}

// ---- feature matcher ----

const Square kRed{10, 10, 20, 20, 230, 20, 20}, kGreen{40, 8, 52, 18, 20, 230, 20}, kBlue{20, 36, 34, 50, 20, 20, 230};

TEST_F(TorchScriptPlugins, ExtractorAloneMatchesMutualNearestNeighboursAndCountsInliers) {
  YAML::Node node = config("torchscript");
  node["extractor"] = save_model("corners", kCornerExtractor);
  node["geometry"] = "homography";
  auto m = matcher(node);
  const ImageRGB a = image_with(96, 64, {kRed, kGreen, kBlue});
  const ImageRGB b = image_with(96, 64, {shifted(kRed, 5, 3), shifted(kGreen, 5, 3), shifted(kBlue, 5, 3)});
  const MatchResult r = m->match(a, b);
  EXPECT_EQ(r.keypoints_a, 12);
  EXPECT_EQ(r.keypoints_b, 12);
  EXPECT_EQ(r.matches, 12);
  EXPECT_EQ(r.inliers, 12);
  ASSERT_EQ(r.points_b.size(), 12u);
  for (const Square& s : {kRed, kGreen, kBlue})
    for (const auto& p : corners(shifted(s, 5, 3))) EXPECT_TRUE(contains(r.points_b, p)) << p.transpose();
}

TEST_F(TorchScriptPlugins, LearnedMatcherMatchesAndRansacKeepsTheConsistentOnes) {
  YAML::Node node = config("torchscript");
  node["extractor"] = save_model("corners", kCornerExtractor);
  node["matcher"] = save_model("equal", kEqualMatcher);
  node["geometry"] = "homography";
  auto m = matcher(node);
  // Red and green move by (5, 3), blue by (-12, 8): one translation explains 8 of the 12 matches.
  const ImageRGB a = image_with(96, 64, {kRed, kGreen, kBlue});
  const ImageRGB b = image_with(96, 64, {shifted(kRed, 5, 3), shifted(kGreen, 5, 3), shifted(kBlue, -12, 8)});
  const MatchResult r = m->match(a, b);
  EXPECT_EQ(r.keypoints_a, 12);
  EXPECT_EQ(r.matches, 12);
  EXPECT_EQ(r.inliers, 8);
  ASSERT_EQ(r.points_b.size(), 8u);
  for (const Square& s : {kRed, kGreen})
    for (const auto& p : corners(shifted(s, 5, 3))) EXPECT_TRUE(contains(r.points_b, p)) << p.transpose();

  // A matcher taking image sizes (width, height) and returning scores: min_score drops the
  // blue corners' 0.2; with geometry none every kept match is a point in b.
  node["matcher"] = save_model("sized_scoring", kSizedScoringMatcher);
  node["geometry"] = "none";
  node["min_score"] = 0.5;
  const MatchResult s = matcher(node)->match(a, b);
  EXPECT_EQ(s.matches, 8);
  EXPECT_EQ(s.inliers, 0);
  EXPECT_EQ(s.points_b.size(), 8u);
}

// A stateful matcher (one match fewer at every call) shows when a forward pass ran: the loop's
// stages that match the same pair with the same settings share one (reuse_results), a new
// pair or reuse_results: false runs the model again.
TEST_F(TorchScriptPlugins, LearnedMatcherRunsOncePerPairForStagesOfOneSetting) {
  torch::jit::Module counting("__torch__.qnav_test.counting");
  counting.register_attribute("calls", c10::IntType::get(), int64_t{0});
  counting.define(R"JIT(
def forward(self, k0, d0, k1, d1):
    self.calls += 1
    m = torch.nonzero((d0.unsqueeze(1) - d1.unsqueeze(0)).abs().sum(2) < 0.0001)
    return m[: max(0, m.size(0) - self.calls + 1)]
)JIT");
  const std::string file = (dir_.path() / "counting.ts").string();
  counting.save(file);
  YAML::Node node = config("torchscript");
  node["extractor"] = save_model("corners", kCornerExtractor);
  node["matcher"] = file;
  node["geometry"] = "none";
  const ImageRGB a = image_with(96, 64, {kRed, kGreen, kBlue});
  const ImageRGB b = image_with(96, 64, {shifted(kRed, 5, 3), shifted(kGreen, 5, 3), shifted(kBlue, 5, 3)});
  auto stop = matcher(node), approach = matcher(node);
  EXPECT_EQ(stop->match(a, b).matches, 12);      // the first pass
  EXPECT_EQ(approach->match(a, b).matches, 12);  // the same pair: the first pass's result
  EXPECT_EQ(stop->match(a, b).matches, 12);
  EXPECT_EQ(stop->match(b, a).matches, 11);      // another pair: the stop's model runs again
  node["reuse_results"] = false;
  auto own = matcher(node);
  EXPECT_EQ(own->match(a, b).matches, 12);
  EXPECT_EQ(own->match(a, b).matches, 11);
}

TEST_F(TorchScriptPlugins, ExtractorSeesGreyOrRgb) {
  YAML::Node node = config("torchscript");
  node["extractor"] = save_model("channels", kChannelExtractor);
  const ImageRGB a = image_with(30, 20, {});
  EXPECT_EQ(matcher(node)->match(a, a).keypoints_a, 3);
  node["grey"] = true;
  EXPECT_EQ(matcher(node)->match(a, a).keypoints_a, 1);
}

TEST_F(TorchScriptPlugins, MatcherErrorsNameTheFileTheOutputAndTheContract) {
  const std::string corners_file = save_model("corners", kCornerExtractor);
  const ImageRGB a = image_with(96, 64, {kRed, kGreen, kBlue});
  auto with = [&](const std::string& extractor, const std::string& match_file) {
    YAML::Node node = config("torchscript");
    node["extractor"] = extractor;
    node["matcher"] = match_file;
    return node;
  };

  const std::string missing = (dir_.path() / "xfeat.ts").string();
  std::string msg = error_of([&] { matcher(with(missing, "")); });
  EXPECT_HAS(msg, "pipeline.feature_matcher.extractor: '" + missing + "': no such file");
  const std::string text = dir_.write("lightglue.ts", "not a model").string();
  msg = error_of([&] { matcher(with(corners_file, text)); });
  EXPECT_HAS(msg, "pipeline.feature_matcher.matcher: '" + text + "' is not a TorchScript file");

  const std::string three = save_model("three_inputs", "def forward(self, k0, d0, k1):\n    return k0\n");
  msg = error_of([&] { matcher(with(corners_file, three)); });
  EXPECT_HAS(msg, "forward takes 3 inputs");
  EXPECT_HAS(msg, "(kpts0, desc0, kpts1, desc1, size0, size1)");

  const std::string bad_kpts = save_model("three_column_keypoints",
                                          "def forward(self, x):\n    return torch.zeros(12, 3), torch.zeros(12, 8)\n");
  msg = error_of([&] { matcher(with(bad_kpts, ""))->match(a, a); });
  EXPECT_HAS(msg, "pipeline.feature_matcher: extractor '" + bad_kpts + "'");
  EXPECT_HAS(msg, "output 'keypoints' is a Float tensor [12, 3]");
  EXPECT_HAS(msg, "[N, 2] float");

  const std::string short_desc =
      save_model("short_descriptors", "def forward(self, x):\n    return torch.zeros(12, 2), torch.zeros(11, 8)\n");
  msg = error_of([&] { matcher(with(short_desc, ""))->match(a, a); });
  EXPECT_HAS(msg, "output 'descriptors' is a Float tensor [11, 8]");
  EXPECT_HAS(msg, "N = 12");

  const std::string float_matches =
      save_model("float_matches", "def forward(self, k0, d0, k1, d1):\n    return torch.zeros(3, 2)\n");
  msg = error_of([&] { matcher(with(corners_file, float_matches))->match(a, a); });
  EXPECT_HAS(msg, "pipeline.feature_matcher: matcher '" + float_matches + "'");
  EXPECT_HAS(msg, "output 'matches' is a Float tensor [3, 2]");
  EXPECT_HAS(msg, "int64");

  const std::string outside =
      save_model("outside", "def forward(self, k0, d0, k1, d1):\n    return torch.tensor([[0, 0], [1, 99]])\n");
  msg = error_of([&] { matcher(with(corners_file, outside))->match(a, a); });
  EXPECT_HAS(msg, "output 'matches' row 1 names keypoint 99 of image b, which has 12 (0 to 11)");

  const std::string raising =
      save_model("raising", "def forward(self, k0, d0, k1, d1):\n    return torch.mm(k0, d1)\n");
  msg = error_of([&] { matcher(with(corners_file, raising))->match(a, a); });
  EXPECT_HAS(msg, "matcher '" + raising + "' on 12 and 12 keypoints failed");
}

}  // namespace
}  // namespace qnav

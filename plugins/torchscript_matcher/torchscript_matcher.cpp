// feature_matcher "torchscript": a user's own TorchScript exports of the paper's XFeat +
// LightGlue (or any extractor and matcher wrapped to the contract below), loaded with
// torch::jit::load; then RANSAC inliers as the orb matcher counts them (keypoint_matching.hpp).
//
// The contract (docs/torchscript.md has export sketches):
//   extractor  forward(image) with image a float tensor [1, 3, H, W] (RGB) or, with grey: true,
//              [1, 1, H, W], pixel values times `scale`, at the image's own size; returns a tuple
//              (or list) (keypoints, descriptors) or a dict with those keys:
//                keypoints   [N, 2] float, x, y in pixels of the image
//                descriptors [N, D] float
//   matcher    forward(kpts0, desc0, kpts1, desc1) or forward(kpts0, desc0, kpts1, desc1, size0,
//              size1), the extractor's outputs for images a (0) and b (1) and, when it takes six
//              inputs, each image's size as an int64 tensor [2] = (width, height); returns
//                matches [M, 2] int64, row (i, j) pairs keypoint i of a with keypoint j of b,
//              alone, or as a tuple (matches, scores) or a dict with keys matches and scores
//              (scores [M] float; matches below min_score are dropped).
//   With `matcher` empty, descriptors are matched in C++: L2 nearest neighbours with the ratio
//   test and the mutual check of the orb matcher (parameters ratio and mutual).
// An output of another shape or type, or a match index outside the keypoints, is a
// qnav::Error naming the file, the output and what was found.
#include <filesystem>
#include <string>
#include <vector>

#include "keypoint_matching.hpp"
#include "qnav/plugin/register.hpp"
#include "torchscript_module.hpp"

namespace {

namespace ts = qnav::torchscript;

struct TorchScriptMatcherOptions {
  // The TorchScript file of the keypoint extractor (XFeat).
  std::string extractor;
  // The TorchScript file of the matcher (LightGlue); empty: mutual nearest neighbours in C++.
  std::string matcher;
  // Feed the extractor one grey channel [1, 1, H, W] instead of RGB [1, 3, H, W].
  bool grey = false;
  // Pixel values (0-255) are multiplied by this.
  double scale = 1.0 / 255.0;
  // Matches the matcher scores below this are dropped (when it returns scores).
  double min_score = 0.0;
  // LibTorch intra-op threads (process-wide).
  int threads = 1;
};

struct Keypoints {
  at::Tensor keypoints;    // [N, 2] float
  at::Tensor descriptors;  // [N, D] float
  int64_t count() const { return keypoints.size(0); }
};

// A model file as the memo of reuse_results tells it apart: its path is in the parameters,
// its size and modification time here, so a model exported again to the same path in one
// process is run afresh.
std::string file_stamp(const std::string& path) {
  if (path.empty()) return " -";
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return " ?";
  const auto time = std::filesystem::last_write_time(path, ec);
  if (ec) return " ?";
  return " " + std::to_string(size) + "@" + std::to_string(time.time_since_epoch().count());
}

class TorchScriptMatcher final : public qnav::FeatureMatcher {
 public:
  static qnav::ParamList parameters() {
    const TorchScriptMatcherOptions d;
    return qnav::matching::with_matching_parameters({
        qnav::required_param<std::string>("extractor", "TorchScript file: image -> keypoints, descriptors (XFeat)"),
        qnav::param<std::string>("matcher", d.matcher,
                                 "TorchScript file: keypoints, descriptors of both -> matches (LightGlue); "
                                 "empty: nearest neighbours in C++ (ratio, mutual)"),
        qnav::param<bool>("grey", d.grey, "give the extractor one grey channel instead of RGB"),
        qnav::param<double>("scale", d.scale, "pixel values 0-255 are multiplied by this").range(1e-6, 1e3),
        qnav::param<double>("min_score", d.min_score, "drop matches the matcher scores below this").range(0.0, 1e6),
        qnav::param<int>("threads", d.threads, "LibTorch intra-op threads (process-wide)").range(1, 64),
    });
  }

  TorchScriptMatcher(const qnav::Params& p, const qnav::PluginContext&)
      : key_(p.key_path()),
        extractor_path_(p.get<std::string>("extractor")),
        matcher_path_(p.get<std::string>("matcher")),
        grey_(p.get<bool>("grey")),
        scale_(p.get_double("scale")),
        min_score_(p.get_double("min_score")),
        options_(qnav::matching::matching_options(p)),
        signature_(qnav::matching::matcher_signature("torchscript", p) + file_stamp(extractor_path_) +
                   file_stamp(matcher_path_)) {
    at::set_num_threads(p.get_int("threads"));
    extractor_ = ts::load_module(key_ + ".extractor", extractor_path_);
    if (const size_t n = ts::forward_arity(extractor_); n != 1)
      throw qnav::ConfigError(key_ + ".extractor: '" + extractor_path_ + "': forward takes " + std::to_string(n) +
                              " inputs; the contract expects one, the image [1, C, H, W]");
    if (!matcher_path_.empty()) {
      matcher_ = ts::load_module(key_ + ".matcher", matcher_path_);
      matcher_arity_ = ts::forward_arity(matcher_);
      if (matcher_arity_ != 4 && matcher_arity_ != 6)
        throw qnav::ConfigError(key_ + ".matcher: '" + matcher_path_ + "': forward takes " +
                                std::to_string(matcher_arity_) +
                                " inputs; the contract expects (kpts0, desc0, kpts1, desc1) or "
                                "(kpts0, desc0, kpts1, desc1, size0, size1)");
    }
  }

  // The stages of one decision that match the same pair with the same settings share one
  // forward pass (reuse_results, as for the OpenCV matchers).
  qnav::MatchResult match(const qnav::ImageRGB& a, const qnav::ImageRGB& b) override {
    return qnav::matching::reuse_or_match(options_.reuse_results, signature_, a, b,
                                          [&] { return match_uncached(a, b); });
  }

 private:
  qnav::MatchResult match_uncached(const qnav::ImageRGB& a, const qnav::ImageRGB& b) {
    if (a.empty() || b.empty()) return {};
    const Keypoints ka = extract(a), kb = extract(b);
    if (matcher_path_.empty()) return match_in_cpp(ka, kb);

    qnav::MatchResult result;
    result.keypoints_a = static_cast<int>(ka.count());
    result.keypoints_b = static_cast<int>(kb.count());
    std::vector<c10::IValue> inputs = {ka.keypoints, ka.descriptors, kb.keypoints, kb.descriptors};
    if (matcher_arity_ == 6) {
      inputs.emplace_back(torch::tensor(std::vector<int64_t>{a.width, a.height}));
      inputs.emplace_back(torch::tensor(std::vector<int64_t>{b.width, b.height}));
    }
    const std::string what = key_ + ": matcher '" + matcher_path_ + "'";
    const c10::IValue out = ts::run(matcher_, inputs,
                                    what + " on " + std::to_string(ka.count()) + " and " +
                                        std::to_string(kb.count()) + " keypoints");
    const char* contract = "matches [M, 2] int64, a tuple (matches, scores [M]) or a dict with those keys";
    const auto parts = out.isTensor() ? std::vector<c10::IValue>{out, c10::IValue()}
                                      : ts::unpack_output(out, {"matches", "scores"}, 1, what, contract);
    const at::Tensor matches = output_tensor(parts[0], "matches", what);
    if (!(matches.dim() == 2 && matches.size(1) == 2 && !matches.is_floating_point() &&
          matches.scalar_type() != torch::kBool))
      fail(what, "matches", matches, "[M, 2] int64 keypoint indices (i in image a, j in image b)");
    const int64_t m = matches.size(0);
    at::Tensor scores;
    if (!parts[1].isNone()) {
      scores = output_tensor(parts[1], "scores", what);
      if (!(scores.dim() == 1 && scores.size(0) == m && scores.is_floating_point()))
        fail(what, "scores", scores, "[M] float with M = " + std::to_string(m) + " (the rows of matches)");
      scores = scores.to(torch::kFloat).contiguous();
    }
    const at::Tensor idx = matches.to(torch::kLong).contiguous();
    const auto ia = idx.accessor<int64_t, 2>();
    const auto pa_ = ka.keypoints.accessor<float, 2>();
    const auto pb_ = kb.keypoints.accessor<float, 2>();
    std::vector<cv::Point2f> pa, pb;
    for (int64_t r = 0; r < m; ++r) {
      for (int side = 0; side < 2; ++side) {
        const int64_t n = side == 0 ? ka.count() : kb.count();
        if (ia[r][side] < 0 || ia[r][side] >= n)
          throw qnav::Error(what + ": output 'matches' row " + std::to_string(r) + " names keypoint " +
                            std::to_string(ia[r][side]) + " of image " + (side == 0 ? "a" : "b") + ", which has " +
                            std::to_string(n) + " (0 to " + std::to_string(n - 1) + ")");
      }
      if (scores.defined() && scores.data_ptr<float>()[r] < min_score_) continue;
      pa.emplace_back(pa_[ia[r][0]][0], pa_[ia[r][0]][1]);
      pb.emplace_back(pb_[ia[r][1]][0], pb_[ia[r][1]][1]);
    }
    qnav::matching::count_inliers(pa, pb, options_, result);
    return result;
  }

 private:
  [[noreturn]] static void fail(const std::string& what, const std::string& name, const c10::IValue& found,
                                const std::string& contract) {
    throw qnav::Error(what + ": output '" + name + "' is a " + ts::describe(found) + "; the contract expects " +
                      contract + " (docs/torchscript.md)");
  }
  static at::Tensor output_tensor(const c10::IValue& v, const std::string& name, const std::string& what) {
    if (!v.isTensor()) fail(what, name, v, "a tensor");
    return v.toTensor();
  }

  Keypoints extract(const qnav::ImageRGB& rgb) {
    at::Tensor x;
    if (grey_) {
      cv::Mat g = qnav::matching::grey_image(rgb);
      x = torch::from_blob(g.data, {1, 1, g.rows, g.cols}, torch::kUInt8).to(torch::kFloat);
    } else {
      x = torch::from_blob(const_cast<std::uint8_t*>(rgb.data.data()), {1, rgb.height, rgb.width, 3}, torch::kUInt8)
              .permute({0, 3, 1, 2})
              .to(torch::kFloat)
              .contiguous();
    }
    x = x.mul(scale_);
    const std::string what = key_ + ": extractor '" + extractor_path_ + "'";
    const c10::IValue out = ts::run(extractor_, {x}, what + " on an input " + ts::shape_of(x));
    const auto parts = ts::unpack_output(out, {"keypoints", "descriptors"}, 0, what,
                                         "a tuple (keypoints [N, 2], descriptors [N, D]) or a dict with those keys");
    Keypoints k{output_tensor(parts[0], "keypoints", what), output_tensor(parts[1], "descriptors", what)};
    if (!(k.keypoints.dim() == 2 && k.keypoints.size(1) == 2 && k.keypoints.is_floating_point()))
      fail(what, "keypoints", k.keypoints, "[N, 2] float (x, y in pixels)");
    const int64_t n = k.keypoints.size(0);
    if (!(k.descriptors.dim() == 2 && k.descriptors.size(0) == n && k.descriptors.is_floating_point()))
      fail(what, "descriptors", k.descriptors, "[N, D] float with N = " + std::to_string(n) + " (the keypoints)");
    k.keypoints = k.keypoints.to(torch::kFloat).contiguous();
    k.descriptors = k.descriptors.to(torch::kFloat).contiguous();
    return k;
  }

  // The orb matcher's matching on the extractor's descriptors, L2 distance.
  qnav::MatchResult match_in_cpp(const Keypoints& ka, const Keypoints& kb) const {
    auto features = [](const Keypoints& k) {
      qnav::matching::Features f;
      const auto p = k.keypoints.accessor<float, 2>();
      for (int64_t i = 0; i < k.count(); ++i) f.keypoints.emplace_back(p[i][0], p[i][1], 1.0f);
      const cv::Mat view(int(k.count()), int(k.descriptors.size(1)), CV_32F,
                         const_cast<float*>(k.descriptors.data_ptr<float>()));
      f.descriptors = view.clone();
      return f;
    };
    return qnav::matching::match_features(features(ka), features(kb), cv::NORM_L2, options_);
  }

  std::string key_, extractor_path_, matcher_path_;
  bool grey_;
  double scale_, min_score_;
  qnav::matching::MatchingOptions options_;
  std::string signature_;
  torch::jit::Module extractor_, matcher_;
  size_t matcher_arity_ = 0;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::FeatureMatcher, TorchScriptMatcher, "torchscript",
                     "Your TorchScript keypoint extractor and matcher exports (XFeat + LightGlue; docs/torchscript.md)")

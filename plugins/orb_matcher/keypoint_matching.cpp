#include "keypoint_matching.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <deque>
#include <mutex>

#include "hamming_knn.hpp"

namespace qnav::matching {

ParamList with_matching_parameters(ParamList detector) {
  const MatchingOptions d;
  ParamList shared = {
      param<double>("ratio", d.ratio, "Lowe ratio test: best / second-best distance below this").range(0.1, 1.0),
      param<bool>("mutual", d.mutual, "keep only matches that are each other's best match"),
      param<std::string>("geometry", d.geometry, "model fitted by RANSAC to count inliers")
          .one_of({"fundamental", "homography", "none"}),
      param<double>("ransac_threshold_px", d.ransac_threshold_px, "RANSAC inlier threshold, pixels").range(0.1, 50),
      param<bool>("reuse_results", d.reuse_results,
                  "hand back the result a matcher of the same settings just gave for the same two images "
                  "(deterministic; false: match every time, as benchmarks do)"),
  };
  detector.insert(detector.end(), shared.begin(), shared.end());
  return detector;
}

MatchingOptions matching_options(const Params& p) {
  MatchingOptions o;
  o.ratio = p.get_double("ratio");
  o.mutual = p.get<bool>("mutual");
  o.geometry = p.get<std::string>("geometry");
  o.ransac_threshold_px = p.get_double("ransac_threshold_px");
  o.reuse_results = p.get<bool>("reuse_results");
  return o;
}

MatchResult match_features(const Features& a, const Features& b, int norm, const MatchingOptions& o) {
  MatchResult result;
  result.keypoints_a = static_cast<int>(a.keypoints.size());
  result.keypoints_b = static_cast<int>(b.keypoints.size());
  // The ratio test needs a second-best neighbour in b.
  if (a.descriptors.empty() || b.descriptors.empty() || a.keypoints.size() < 2 || b.keypoints.size() < 2) return result;

  std::vector<std::vector<cv::DMatch>> ab, ba;
  if (norm == cv::NORM_HAMMING && a.descriptors.type() == CV_8U && b.descriptors.type() == CV_8U &&
      a.descriptors.cols == b.descriptors.cols) {
    // Binary descriptors: BFMatcher's neighbours, counted without its per-pair calls (hamming_knn.hpp).
    ab = hamming_knn(a.descriptors, b.descriptors, 2);
    if (o.mutual) ba = hamming_knn(b.descriptors, a.descriptors, 1);
  } else {
    cv::BFMatcher bf(norm);
    bf.knnMatch(a.descriptors, b.descriptors, ab, 2);
    if (o.mutual) bf.knnMatch(b.descriptors, a.descriptors, ba, 1);
  }
  std::vector<cv::Point2f> pa, pb;
  for (const auto& m : ab) {
    if (m.size() < 2 || m[0].distance >= o.ratio * m[1].distance) continue;
    if (o.mutual && (ba[m[0].trainIdx].empty() || ba[m[0].trainIdx][0].trainIdx != m[0].queryIdx)) continue;
    pa.push_back(a.keypoints[m[0].queryIdx].pt);
    pb.push_back(b.keypoints[m[0].trainIdx].pt);
  }
  count_inliers(pa, pb, o, result);
  return result;
}

void count_inliers(const std::vector<cv::Point2f>& pa, const std::vector<cv::Point2f>& pb, const MatchingOptions& o,
                   MatchResult& result) {
  result.matches = static_cast<int>(pa.size());
  if (o.geometry == "none") {
    for (const auto& p : pb) result.points_b.emplace_back(p.x, p.y);
    return;
  }
  const size_t min_points = o.geometry == "fundamental" ? 8 : 4;
  if (pa.size() < min_points) return;
  cv::Mat mask;
  if (o.geometry == "fundamental")
    cv::findFundamentalMat(pa, pb, cv::FM_RANSAC, o.ransac_threshold_px, 0.99, mask);
  else
    cv::findHomography(pa, pb, cv::RANSAC, o.ransac_threshold_px, mask);
  result.inliers = mask.empty() ? 0 : cv::countNonZero(mask);
  for (int i = 0; i < mask.rows; ++i)
    if (mask.at<uchar>(i)) result.points_b.emplace_back(pb[i].x, pb[i].y);
}

cv::Mat grey_image(const ImageRGB& rgb) {
  if (rgb.empty()) return {};
  // Wrap the buffer without copying; the detectors want one grey channel.
  const cv::Mat view(rgb.height, rgb.width, CV_8UC3, const_cast<std::uint8_t*>(rgb.data.data()));
  cv::Mat grey;
  cv::cvtColor(view, grey, cv::COLOR_RGB2GRAY);
  return grey;
}

std::string matcher_signature(const std::string& type, const Params& params) {
  // Decimals to the last bit (hexadecimal floats): to_yaml_text's six significant digits would
  // give 0.0012345678 and 0.0012345699 one signature.
  auto exact = [](double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%a", v);
    return std::string(buf);
  };
  std::string s = type;
  for (const auto& [name, value] : params.items()) {
    s += " " + name + "=";
    if (const double* d = std::get_if<double>(&value)) {
      s += exact(*d);
    } else if (const auto* list = std::get_if<std::vector<double>>(&value)) {
      for (double v : *list) s += exact(v) + ",";
    } else {
      s += to_yaml_text(value);
    }
  }
  return s;
}

namespace {

bool same_image(const ImageRGB& x, const ImageRGB& y) {
  return x.width == y.width && x.height == y.height && x.data == y.data;
}

// The last few pairs matched in this process, by matcher signature.
class MatchMemo {
 public:
  bool find(const std::string& signature, const ImageRGB& a, const ImageRGB& b, MatchResult& out) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Entry& e : entries_)
      if (e.signature == signature && same_image(e.b, b) && same_image(e.a, a)) {
        out = e.result;
        return true;
      }
    return false;
  }
  void add(const std::string& signature, const ImageRGB& a, const ImageRGB& b, const MatchResult& result) {
    std::lock_guard<std::mutex> lock(mutex_);
    entries_.push_front({signature, a, b, result});
    if (entries_.size() > kEntries) entries_.pop_back();
  }

 private:
  // A decision matches one pair per matcher configuration; a few entries cover a pipeline
  // whose stages use two or three configurations.
  static constexpr size_t kEntries = 4;
  struct Entry {
    std::string signature;
    ImageRGB a, b;
    MatchResult result;
  };
  std::mutex mutex_;
  std::deque<Entry> entries_;
};

MatchMemo& match_memo() {
  static MatchMemo memo;
  return memo;
}

}  // namespace

MatchResult reuse_or_match(bool reuse, const std::string& signature, const ImageRGB& a, const ImageRGB& b,
                           const std::function<MatchResult()>& match) {
  MatchResult result;
  if (reuse && match_memo().find(signature, a, b, result)) return result;
  result = match();
  if (reuse) match_memo().add(signature, a, b, result);
  return result;
}

DetectorMatcher::DetectorMatcher(cv::Ptr<cv::Feature2D> detector, int norm, MatchingOptions options,
                                 std::string signature)
    : detector_(std::move(detector)), norm_(norm), options_(std::move(options)), signature_(std::move(signature)) {}

MatchResult DetectorMatcher::match(const ImageRGB& a, const ImageRGB& b) {
  return reuse_or_match(options_.reuse_results, signature_, a, b, [&] {
    // The loop matches the one goal image against every decision's view: its features are
    // found once and kept while `a` is the same image (compared byte for byte, so a new goal or
    // an edited one is detected again; detection is deterministic, so nothing else changes).
    if (!cached_ || !same_image(a, cached_a_)) {
      const cv::Mat ga = grey_image(a);
      cached_fa_ = ga.empty() ? Features{} : detect(ga);
      cached_a_ = a;
      cached_ = true;
    }
    const cv::Mat gb = grey_image(b);
    const Features fb = gb.empty() ? Features{} : detect(gb);
    return match_features(cached_fa_, fb, norm_, options_);
  });
}

Features DetectorMatcher::detect(const cv::Mat& grey) {
  Features f;
  detector_->detectAndCompute(grey, cv::noArray(), f.keypoints, f.descriptors);
  return f;
}

}  // namespace qnav::matching

#pragma once
// The matching core the "orb", "sift" and "akaze" feature matchers share: brute-force kNN
// matching of two descriptor sets, Lowe's ratio test, an optional mutual (cross) check, and
// RANSAC on a fundamental matrix or a homography whose inliers count as the evidence that
// two images show the same thing. Each matcher only says how it finds keypoints.
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <functional>
#include <string>
#include <vector>

#include "qnav/config/params.hpp"
#include "qnav/stages/feature_matcher.hpp"

namespace qnav::matching {

struct MatchingOptions {
  // Lowe's ratio test: keep a match whose best distance is below ratio x the second best.
  double ratio = 0.8;
  // Keep only matches that are also the best match from image b back to image a.
  bool mutual = true;
  // The model RANSAC fits to count inliers: "fundamental", "homography" or "none".
  std::string geometry = "fundamental";
  // RANSAC inlier threshold in pixels.
  double ransac_threshold_px = 3.0;
  // Reuse the result of a matcher with the same signature for the same pair (DetectorMatcher).
  bool reuse_results = true;
};

// `detector` (a matcher's own parameters) followed by the MatchingOptions parameters,
// which every matcher declares with the same names, defaults and ranges.
ParamList with_matching_parameters(ParamList detector);
MatchingOptions matching_options(const Params& params);

struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;  // one row per keypoint
};

// Matches `a` to `b` with descriptor distance `norm` (cv::NORM_HAMMING, cv::NORM_L2).
// keypoints_a/b, matches, inliers and points_b as FeatureMatcher documents them.
MatchResult match_features(const Features& a, const Features& b, int norm, const MatchingOptions& options);

// The geometric half of match_features, for matchers that find correspondences their own way
// (the `torchscript` matcher's learned one): pa[i] <-> pb[i] are the putative matches in
// pixels; sets result.matches, and result.inliers and result.points_b as FeatureMatcher
// documents them (RANSAC on options.geometry, every match's point in b for "none").
void count_inliers(const std::vector<cv::Point2f>& pa, const std::vector<cv::Point2f>& pb,
                   const MatchingOptions& options, MatchResult& result);

// The grey image a detector runs on (8-bit, one channel); empty for an empty image.
cv::Mat grey_image(const ImageRGB& rgb);

// What makes two matchers give the same result for the same pair: the type and every
// parameter ("orb features=1000 ratio=0.8 ...").
std::string matcher_signature(const std::string& type, const Params& params);

// The result a matcher of `signature` just gave for (a, b) (compared byte for byte), from the
// process-wide memo of the last few pairs (see DetectorMatcher), else `match()`, kept there.
// With `reuse` false: `match()`, and nothing kept.
MatchResult reuse_or_match(bool reuse, const std::string& signature, const ImageRGB& a, const ImageRGB& b,
                           const std::function<MatchResult()>& match);

// A FeatureMatcher over one OpenCV detector-descriptor: detect in both images, then
// match_features. Subclasses pick the detector and may override how features are found.
//
// In one decision the loop may match the same pair (I_g, the view) in several stages: the
// feature_match stop, the match_approach node generator and the shortcut trigger each hold a
// matcher built from one ${templates.matcher} block. Matching is deterministic (detection,
// brute-force kNN, and RANSAC with OpenCV's fixed seed), so a matcher with the same
// `signature` that was just given the same two images (compared byte for byte) hands back
// that result instead of matching again (a process-wide memo of the last few pairs).
class DetectorMatcher : public FeatureMatcher {
 public:
  DetectorMatcher(cv::Ptr<cv::Feature2D> detector, int norm, MatchingOptions options, std::string signature);
  MatchResult match(const ImageRGB& a, const ImageRGB& b) override;

 protected:
  // Keypoints and descriptors of one grey image (detectAndCompute unless overridden).
  virtual Features detect(const cv::Mat& grey);
  cv::Ptr<cv::Feature2D> detector_;

 private:
  int norm_;
  MatchingOptions options_;
  std::string signature_;
  // The last `a` image and its features (the goal image, matched against every view).
  bool cached_ = false;
  ImageRGB cached_a_;
  Features cached_fa_;
};

}  // namespace qnav::matching

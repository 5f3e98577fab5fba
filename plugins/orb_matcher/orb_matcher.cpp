// feature_matcher "orb": ORB keypoints (OpenCV), brute-force Hamming kNN matching with Lowe's
// ratio test and mutual check, then RANSAC on a fundamental matrix or homography to count
// geometrically consistent inliers. A classical stand-in for the paper's XFeat + LightGlue
// that needs no learned weights. The matching half lives in keypoint_matching.hpp, shared
// with "sift" and "akaze".
#include "keypoint_matching.hpp"
#include "qnav/plugin/register.hpp"

namespace {

struct OrbOptions {
  // Maximum keypoints kept per image (the strongest by Harris score).
  int features = 1000;
  // Pyramid decimation ratio between levels.
  double scale_factor = 1.2;
  // Pyramid levels.
  int levels = 8;
  // FAST corner threshold on grey levels.
  int fast_threshold = 12;
};

class OrbMatcher final : public qnav::matching::DetectorMatcher {
 public:
  static qnav::ParamList parameters() {
    const OrbOptions d;
    return qnav::matching::with_matching_parameters({
        qnav::param<int>("features", d.features, "maximum ORB keypoints per image").range(10, 100000),
        qnav::param<double>("scale_factor", d.scale_factor, "ORB pyramid decimation ratio").range(1.01, 2.0),
        qnav::param<int>("levels", d.levels, "ORB pyramid levels").range(1, 16),
        qnav::param<int>("fast_threshold", d.fast_threshold, "FAST corner threshold").range(1, 255),
    });
  }

  OrbMatcher(const qnav::Params& p, const qnav::PluginContext&)
      : DetectorMatcher(
            cv::ORB::create(p.get_int("features"), static_cast<float>(p.get_double("scale_factor")),
                            p.get_int("levels"), 31, 0, 2, cv::ORB::HARRIS_SCORE, 31, p.get_int("fast_threshold")),
            cv::NORM_HAMMING, qnav::matching::matching_options(p),
            qnav::matching::matcher_signature("orb", p)) {}
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::FeatureMatcher, OrbMatcher, "orb", "ORB keypoints, ratio test, RANSAC inlier count")

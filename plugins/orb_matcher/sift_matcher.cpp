// feature_matcher "sift": SIFT keypoints and descriptors (OpenCV features2d; the patent
// expired in 2020), L2 kNN matching, ratio test, mutual check and RANSAC inliers as in
// keypoint_matching.hpp. Slower than ORB, steadier under scale and viewpoint change.
#include "keypoint_matching.hpp"
#include "qnav/plugin/register.hpp"

namespace {

struct SiftOptions {
  // Keypoints kept per image, strongest first (0 = all that pass the thresholds).
  int features = 1000;
  // Scale levels per octave of the difference-of-Gaussians pyramid (Lowe: 3).
  int octave_layers = 3;
  // Drops weak extrema in low-contrast regions; larger = fewer keypoints.
  double contrast_threshold = 0.04;
  // Drops edge-like extrema; larger = more keypoints.
  double edge_threshold = 10.0;
  // Blur of the input image at octave 0.
  double sigma = 1.6;
};

class SiftMatcher final : public qnav::matching::DetectorMatcher {
 public:
  static qnav::ParamList parameters() {
    const SiftOptions d;
    return qnav::matching::with_matching_parameters({
        qnav::param<int>("features", d.features, "maximum SIFT keypoints per image (0 = all)").range(0, 100000),
        qnav::param<int>("octave_layers", d.octave_layers, "DoG scale levels per octave").range(1, 10),
        qnav::param<double>("contrast_threshold", d.contrast_threshold, "minimum DoG contrast of a keypoint")
            .range(0.001, 0.5),
        qnav::param<double>("edge_threshold", d.edge_threshold, "maximum principal-curvature ratio (edge rejection)")
            .range(1.0, 100.0),
        qnav::param<double>("sigma", d.sigma, "Gaussian blur at octave 0, pixels").range(0.5, 5.0),
    });
  }

  SiftMatcher(const qnav::Params& p, const qnav::PluginContext&)
      : DetectorMatcher(
            cv::SIFT::create(p.get_int("features"), p.get_int("octave_layers"), p.get_double("contrast_threshold"),
                             p.get_double("edge_threshold"), p.get_double("sigma")),
            cv::NORM_L2, qnav::matching::matching_options(p),
            qnav::matching::matcher_signature("sift", p)) {}
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::FeatureMatcher, SiftMatcher, "sift", "SIFT keypoints, L2 ratio test, RANSAC inlier count")

// feature_matcher "akaze": AKAZE keypoints in a nonlinear scale space with binary M-LDB
// descriptors (OpenCV features2d), Hamming kNN matching, ratio test, mutual check and
// RANSAC inliers as in keypoint_matching.hpp. Edges stay sharp across scales, which suits
// the flat, piecewise-uniform surfaces of indoor renders.
#include <opencv2/features2d.hpp>

#include "keypoint_matching.hpp"
#include "qnav/plugin/register.hpp"

namespace {

struct AkazeOptions {
  // Keypoints kept per image, strongest first (0 = all above the threshold). OpenCV 4.6's
  // AKAZE has no cap of its own, so the strongest are kept before descriptors are computed.
  int features = 1000;
  // Detector response threshold; larger = fewer keypoints.
  double threshold = 0.001;
  // Octaves of the scale space.
  int octaves = 4;
  // Sublevels per octave.
  int octave_layers = 4;
  // Conductance function of the nonlinear diffusion.
  std::string diffusivity = "pm_g2";
};

cv::KAZE::DiffusivityType diffusivity_of(const std::string& name) {
  if (name == "pm_g1") return cv::KAZE::DIFF_PM_G1;
  if (name == "weickert") return cv::KAZE::DIFF_WEICKERT;
  if (name == "charbonnier") return cv::KAZE::DIFF_CHARBONNIER;
  return cv::KAZE::DIFF_PM_G2;
}

class AkazeMatcher final : public qnav::matching::DetectorMatcher {
 public:
  static qnav::ParamList parameters() {
    const AkazeOptions d;
    return qnav::matching::with_matching_parameters({
        qnav::param<int>("features", d.features, "maximum AKAZE keypoints per image (0 = all)").range(0, 100000),
        qnav::param<double>("threshold", d.threshold, "detector response threshold").range(1e-6, 0.1),
        qnav::param<int>("octaves", d.octaves, "octaves of the nonlinear scale space").range(1, 8),
        qnav::param<int>("octave_layers", d.octave_layers, "sublevels per octave").range(1, 8),
        qnav::param<std::string>("diffusivity", d.diffusivity, "conductance function of the diffusion")
            .one_of({"pm_g1", "pm_g2", "weickert", "charbonnier"}),
    });
  }

  AkazeMatcher(const qnav::Params& p, const qnav::PluginContext&)
      : DetectorMatcher(
            cv::AKAZE::create(cv::AKAZE::DESCRIPTOR_MLDB, 0, 3, static_cast<float>(p.get_double("threshold")),
                              p.get_int("octaves"), p.get_int("octave_layers"),
                              diffusivity_of(p.get<std::string>("diffusivity"))),
            cv::NORM_HAMMING, qnav::matching::matching_options(p),
            qnav::matching::matcher_signature("akaze", p)),
        features_(p.get_int("features")) {}

 protected:
  qnav::matching::Features detect(const cv::Mat& grey) override {
    qnav::matching::Features f;
    detector_->detect(grey, f.keypoints);
    if (features_ > 0) cv::KeyPointsFilter::retainBest(f.keypoints, features_);
    detector_->compute(grey, f.keypoints, f.descriptors);
    return f;
  }

 private:
  int features_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::FeatureMatcher, AkazeMatcher, "akaze", "AKAZE keypoints, binary descriptors, RANSAC inliers")

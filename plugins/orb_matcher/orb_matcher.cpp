// feature_matcher "orb": ORB keypoints (OpenCV), brute-force Hamming kNN matching with Lowe's
// ratio test and mutual check, then RANSAC on a fundamental matrix or homography to count
// geometrically consistent inliers. A classical stand-in for the paper's XFeat + LightGlue
// that needs no learned weights.
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "qnav/plugin/register.hpp"
#include "qnav/stages/feature_matcher.hpp"

namespace {

class OrbMatcher final : public qnav::FeatureMatcher {
 public:
  static qnav::ParamList parameters() {
    return {
        qnav::param<int>("features", 1000, "maximum ORB keypoints per image").range(10, 100000),
        qnav::param<double>("scale_factor", 1.2, "ORB pyramid decimation ratio").range(1.01, 2.0),
        qnav::param<int>("levels", 8, "ORB pyramid levels").range(1, 16),
        qnav::param<int>("fast_threshold", 12, "FAST corner threshold").range(1, 255),
        qnav::param<double>("ratio", 0.8, "Lowe ratio test: best / second-best distance below this").range(0.1, 1.0),
        qnav::param<bool>("mutual", true, "keep only matches that are each other's best match"),
        qnav::param<std::string>("geometry", "fundamental", "model fitted by RANSAC to count inliers")
            .one_of({"fundamental", "homography", "none"}),
        qnav::param<double>("ransac_threshold_px", 3.0, "RANSAC inlier threshold, pixels").range(0.1, 50),
    };
  }

  OrbMatcher(const qnav::Params& p, const qnav::PluginContext&)
      : ratio_(p.get_double("ratio")),
        mutual_(p.get<bool>("mutual")),
        geometry_(p.get<std::string>("geometry")),
        ransac_px_(p.get_double("ransac_threshold_px")) {
    orb_ = cv::ORB::create(p.get_int("features"), static_cast<float>(p.get_double("scale_factor")), p.get_int("levels"),
                           31, 0, 2, cv::ORB::HARRIS_SCORE, 31, p.get_int("fast_threshold"));
  }

  qnav::MatchResult match(const qnav::ImageRGB& a, const qnav::ImageRGB& b) override {
    qnav::MatchResult result;
    std::vector<cv::KeyPoint> ka, kb;
    cv::Mat da, db;
    detect(a, ka, da);
    detect(b, kb, db);
    result.keypoints_a = static_cast<int>(ka.size());
    result.keypoints_b = static_cast<int>(kb.size());
    if (da.empty() || db.empty() || ka.size() < 2 || kb.size() < 2) return result;

    cv::BFMatcher bf(cv::NORM_HAMMING);
    std::vector<std::vector<cv::DMatch>> ab, ba;
    bf.knnMatch(da, db, ab, 2);
    if (mutual_) bf.knnMatch(db, da, ba, 1);
    std::vector<cv::Point2f> pa, pb;
    for (const auto& m : ab) {
      if (m.size() < 2 || m[0].distance >= ratio_ * m[1].distance) continue;
      if (mutual_ && (ba[m[0].trainIdx].empty() || ba[m[0].trainIdx][0].trainIdx != m[0].queryIdx)) continue;
      pa.push_back(ka[m[0].queryIdx].pt);
      pb.push_back(kb[m[0].trainIdx].pt);
    }
    result.matches = static_cast<int>(pa.size());
    if (geometry_ == "none") {
      for (const auto& p : pb) result.points_b.emplace_back(p.x, p.y);
      return result;
    }
    const size_t min_points = geometry_ == "fundamental" ? 8 : 4;
    if (pa.size() < min_points) return result;
    cv::Mat mask;
    if (geometry_ == "fundamental") cv::findFundamentalMat(pa, pb, cv::FM_RANSAC, ransac_px_, 0.99, mask);
    else cv::findHomography(pa, pb, cv::RANSAC, ransac_px_, mask);
    result.inliers = mask.empty() ? 0 : cv::countNonZero(mask);
    for (int i = 0; i < mask.rows; ++i)
      if (mask.at<uchar>(i)) result.points_b.emplace_back(pb[i].x, pb[i].y);
    return result;
  }

 private:
  void detect(const qnav::ImageRGB& img, std::vector<cv::KeyPoint>& kps, cv::Mat& desc) {
    if (img.empty()) return;
    // Wrap the buffer without copying; ORB wants one grey channel.
    const cv::Mat rgb(img.height, img.width, CV_8UC3, const_cast<std::uint8_t*>(img.data.data()));
    cv::Mat grey;
    cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
    orb_->detectAndCompute(grey, cv::noArray(), kps, desc);
  }

  double ratio_;
  bool mutual_;
  std::string geometry_;
  double ransac_px_;
  cv::Ptr<cv::ORB> orb_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::FeatureMatcher, OrbMatcher, "orb", "ORB keypoints, ratio test, RANSAC inlier count")

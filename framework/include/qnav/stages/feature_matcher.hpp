#pragma once
#include <Eigen/Core>
#include <vector>

#include "qnav/plugin/plugin.hpp"
#include "qnav/types/image.hpp"

namespace qnav {

struct MatchResult {
  int keypoints_a = 0, keypoints_b = 0;
  int matches = 0;  // putative correspondences after the matcher's own filtering
  int inliers = 0;  // correspondences consistent with a geometric model (0 if not estimated)
  // Pixel positions in image b of the inliers (of the matches when no model is fitted), so a
  // caller can look up depth where the goal was recognised.
  std::vector<Eigen::Vector2f> points_b;
};

// Keypoint matching between the goal image I_g and a view (paper: XFeat + LightGlue); it
// triggers shortcut nodes and stop decisions.
class FeatureMatcher : public Plugin {
 public:
  static constexpr const char* kStageName = "feature_matcher";
  ~FeatureMatcher() override;
  virtual MatchResult match(const ImageRGB& a, const ImageRGB& b) = 0;
};

}  // namespace qnav

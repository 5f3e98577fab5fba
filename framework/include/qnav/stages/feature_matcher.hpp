#pragma once
#include "qnav/plugin/plugin.hpp"
#include "qnav/types/image.hpp"

namespace qnav {

struct MatchResult {
  int keypoints_a = 0, keypoints_b = 0;
  int matches = 0;  // putative correspondences after the matcher's own filtering
  int inliers = 0;  // correspondences consistent with a geometric model (0 if not estimated)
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

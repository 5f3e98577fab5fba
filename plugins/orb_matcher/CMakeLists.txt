# One library, three feature_matcher types (orb, sift, akaze) over one matching core. The
# target keeps its first name, qnav_plugin_orb_matcher, which tests and tools depend on.
qnav_add_plugin(NAME orb_matcher SOURCES keypoint_matching.cpp orb_matcher.cpp sift_matcher.cpp akaze_matcher.cpp
  LINK opencv_core opencv_imgproc opencv_features2d opencv_calib3d)

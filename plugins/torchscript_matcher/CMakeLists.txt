# feature_matcher `torchscript`: a user's TorchScript exports of a keypoint extractor and a
# matcher (XFeat + LightGlue; contract in torchscript_matcher.cpp and docs/torchscript.md).
# The orb matcher's matching core (ratio test, mutual check, RANSAC inliers) is compiled in
# from plugins/orb_matcher so that both count inliers by the same rule; the TorchScript
# helpers come from plugins/torchscript_detector. torchscript_matcher.cpp is the one torch
# translation unit.
qnav_add_plugin(NAME torchscript_matcher
  SOURCES torchscript_matcher.cpp "${PROJECT_SOURCE_DIR}/plugins/orb_matcher/keypoint_matching.cpp"
  LINK ${TORCH_LIBRARIES} opencv_core opencv_imgproc opencv_features2d opencv_calib3d)
target_include_directories(qnav_plugin_torchscript_matcher PRIVATE
  "${PROJECT_SOURCE_DIR}/plugins/orb_matcher" "${PROJECT_SOURCE_DIR}/plugins/torchscript_detector")
target_include_directories(qnav_plugin_torchscript_matcher SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})

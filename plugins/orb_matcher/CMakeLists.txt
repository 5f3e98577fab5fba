qnav_add_plugin(NAME orb_matcher SOURCES orb_matcher.cpp
  LINK opencv_core opencv_features2d opencv_calib3d)

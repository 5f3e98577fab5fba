#pragma once
// Pinhole camera model of the forward RGB-D sensor (paper: 256x256, 90°x90° FOV).
namespace qnav {

struct CameraModel {
  int width = 256;
  int height = 256;
  double fx = 128.0, fy = 128.0;  // focal lengths in pixels
  double cx = 127.5, cy = 127.5;  // principal point in pixels
  double min_depth = 0.1;         // metres; closer readings are invalid
  double max_depth = 10.0;        // metres; farther readings are invalid

  // A camera with the given size and full horizontal / vertical field of view in degrees.
  static CameraModel from_fov(int width, int height, double hfov_deg, double vfov_deg);
};

}  // namespace qnav

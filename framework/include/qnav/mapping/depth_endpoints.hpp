#pragma once
// Depth cleaning shared by the occupancy maps (and the stock OctoMap benchmark), so every
// backend integrates exactly the same rays:
//  - a reading within max_range is a hit: free space up to it, an occupied voxel at it;
//  - +Inf (no surface within the sensor's range) or a reading beyond max_range clears space up
//    to max_range only;
//  - NaN (an invalid pixel: a real depth camera reports dropouts, glare and edges so), 0, a
//    reading below min_depth and -Inf (too near to measure) integrate nothing: clearing along
//    them could clear through a surface the sensor did not see.
// These are the conventions of ROS REP 117 for depth and range readings.
#include <Eigen/Geometry>
#include <vector>

#include "qnav/types/camera.hpp"
#include "qnav/types/image.hpp"
#include "qnav/types/pose.hpp"

namespace qnav {

struct DepthEndpoints {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> hits;    // surfaces within range
  std::vector<Eigen::Vector3d> clears;  // free up to here (max_range along the pixel's ray)
  Eigen::AlignedBox3d bounds;           // origin and every endpoint
  // Unit ray directions per pixel in the body frame, kept between frames of one camera.
  std::vector<Eigen::Vector3d> unit_rays;
  std::vector<double> ray_norms;  // |(1, -(u-cx)/fx, -(v-cy)/fy)|: z-depth to range
  CameraModel rays_camera;
  int rays_stride = 0;
};

// The camera looks along body x (y left, z up); pixel (u, v) looks along (1, -(u-cx)/fx, -(v-cy)/fy).
void depth_endpoints(const DepthImage& depth, const Pose& camera_pose, const CameraModel& camera, double max_range,
                     int pixel_stride, DepthEndpoints& out);

}  // namespace qnav

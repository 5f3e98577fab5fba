#pragma once
// b^obj_t of Eq. 1: "estimated by back-projecting pixels inside the 2D bounding box into 3D
// space using the depth observation", made robust to depth outliers.
#include <Eigen/Geometry>

#include "qnav/memory/memory_options.hpp"
#include "qnav/types/camera.hpp"
#include "qnav/types/detection.hpp"
#include "qnav/types/image.hpp"
#include "qnav/types/pose.hpp"

namespace qnav {

struct ObjectBoxEstimate {
  bool valid = false;
  Eigen::AlignedBox3d box;   // world frame
  int pixels = 0;            // valid depth pixels kept
  double median_depth = 0.0; // metres
};

// The detection's mask pixels (its box when it has no mask) with a valid depth reading are
// back-projected; pixels farther than options.depth_band from the median depth are dropped
// and the box spans the options.box_percentile..(1 - box_percentile) range on each axis.
// Invalid (NaN, 0, out of range) depth pixels are skipped. `valid` is false when fewer than
// options.min_object_pixels remain.
ObjectBoxEstimate estimate_object_box(const Detection& detection, const DepthImage& depth, const Pose& camera_pose,
                                      const CameraModel& camera, const MemoryOptions& options);

}  // namespace qnav

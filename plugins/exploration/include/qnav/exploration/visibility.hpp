#pragma once
// What a viewpoint would see, against the online map (occlusion-aware ray casting):
//  - InformationGain: IG_i of Eq. 3, the number of unknown voxels inside the camera frustum and
//    range that rays from the viewpoint reach before an occupied voxel;
//  - BoxCoverage: Cov_i of Eq. 4, the fraction of an object's 3D box surface in the frustum,
//    in range, facing the camera and in line of sight.
// Both take the camera level (pitch 0) with the viewpoint's yaw, as the quadrotor flies.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <vector>

#include "qnav/stages/occupancy_map.hpp"

namespace qnav::exploration {

struct Frustum {
  double hfov = M_PI / 2, vfov = M_PI / 2;  // full angles, radians
  double range = 4.5;                        // metres
  // `d` (world) seen by a level camera with heading `yaw`.
  bool contains(const Eigen::Vector3d& d, double yaw) const;
  // The same with cos(yaw), sin(yaw) given (loops over many directions for one yaw).
  bool contains(const Eigen::Vector3d& d, double cos_yaw, double sin_yaw) const;
};

// IG for several yaws of one position from one casting of rays around the full circle: rays
// every `ray_step` radians in azimuth and elevation (|elevation| <= vfov/2); an unknown voxel
// counts once (near the position, where rays overlap) or once per ray crossing it (farther,
// where rays are more than a voxel apart); for a yaw, the counts of the rays inside its
// frustum are summed.
class InformationGain {
 public:
  InformationGain(const Frustum& frustum, double ray_step);
  std::vector<int> evaluate(const OccupancyMap& map, const Eigen::Vector3d& position, const std::vector<double>& yaws);
  // The IG of one yaw where every voxel is unknown: the most a viewpoint can score, the scale
  // of the `frustum` normalisation of IG.
  int unknown_world_gain(double resolution);
  size_t rays() const { return dirs_.size(); }

 private:
  template <class StateOf>
  std::vector<int> cast(double resolution, const Eigen::Vector3d& position, const std::vector<double>& yaws,
                        const StateOf& state_of);
  Frustum frustum_;
  double ray_step_;
  std::vector<Eigen::Vector3d> dirs_;
  std::vector<int> counts_;
  // Voxels already counted in this evaluation: a cube of stamps around the position.
  std::vector<std::uint32_t> stamp_;
  int side_ = 0;
  std::uint32_t tag_ = 0;
};

// Cov for one object box: its six faces sampled every `spacing` metres.
class BoxCoverage {
 public:
  BoxCoverage(const Eigen::AlignedBox3d& box, double spacing);
  // Occupied voxels inside the box (grown by one voxel) belong to the object and do not
  // occlude it; unknown voxels occlude only with `unknown_occludes`.
  double evaluate(const OccupancyMap& map, const Eigen::Vector3d& position, double yaw, const Frustum& frustum,
                  bool unknown_occludes) const;
  double area() const { return area_; }

 private:
  struct Sample {
    Eigen::Vector3d point, normal;
    double area;
  };
  Eigen::AlignedBox3d box_;
  std::vector<Sample> samples_;
  double area_ = 0.0;
};

// Line of sight from `a` to `b` on the map: no occupied voxel (or unknown one, with
// `unknown_occludes`) strictly between a's voxel and b's voxel; voxels inside `ignore` are
// passed through.
bool line_of_sight(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b, bool unknown_occludes,
                   const Eigen::AlignedBox3d* ignore = nullptr);

}  // namespace qnav::exploration

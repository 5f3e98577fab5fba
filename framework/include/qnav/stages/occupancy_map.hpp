#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>
#include <Eigen/Geometry>

#include "qnav/plugin/plugin.hpp"
#include "qnav/types/camera.hpp"
#include "qnav/types/image.hpp"
#include "qnav/types/pose.hpp"

namespace qnav {

enum class VoxelState { unknown, free, occupied };

// The first occupied voxel along a ray (MapRayHit::hit false: none within the range).
struct MapRayHit {
  bool hit = false;
  double distance = 0.0;        // from the origin to the occupied voxel's entry, metres
  Eigen::Vector3i voxel = Eigen::Vector3i::Zero();  // key: floor(p / resolution)
  int unknown_crossed = 0;      // unknown voxels passed before it
};

// The online 3D occupancy grid ("Action Node Set Update": frontier extraction and safe A*).
class OccupancyMap : public Plugin {
 public:
  static constexpr const char* kStageName = "occupancy_map";
  ~OccupancyMap() override;
  // Forgets everything (a new episode).
  virtual void reset() = 0;
  // Integrates one depth frame taken by `camera` at `camera_pose` (camera looks along body x).
  virtual void integrate(const DepthImage& depth, const Pose& camera_pose, const CameraModel& camera) = 0;
  virtual VoxelState state(const Eigen::Vector3d& point) const = 0;
  // The state of voxel `key` (floor(p / resolution)): what the visibility and frontier code
  // asks millions of times; backends answer it without converting to metres and back.
  virtual VoxelState voxel_state(const Eigen::Vector3i& key) const;
  virtual double resolution() const = 0;
  // Bounds of everything observed so far (empty box before the first frame).
  virtual Eigen::AlignedBox3d known_bounds() const = 0;
  // Integrations so far; with changed_region() it lets consumers (frontier detection) update
  // incrementally instead of rescanning the whole map.
  virtual std::uint64_t update_count() const = 0;
  // The union of the regions changed by the integrations after `since` (an update_count()
  // value); all of known_bounds() when `since` is too old for the map to tell.
  virtual Eigen::AlignedBox3d changed_region(std::uint64_t since) const = 0;
  // The voxels (keys: floor(p / resolution)) whose state changed in the integrations after
  // `since`, appended to `out` (a voxel may appear more than once). False when the map cannot
  // tell (`since` too old, or not kept by this backend): use changed_region() then. Frontier
  // detection re-examines only these voxels and their neighbours.
  virtual bool changed_voxels(std::uint64_t since, std::vector<Eigen::Vector3i>& out) const;

  // Ray casting (occlusion tests of viewpoints): walks the voxels from `origin` along
  // `direction` up to `max_range`. The default walks state(); backends may do better.
  virtual MapRayHit cast_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range) const;
  // Clearance for planning: distance from `p` to the nearest occupied voxel centre (and unknown
  // one when `unknown_is_obstacle`), at most `max_distance`. The default searches the voxels
  // within max_distance.
  virtual double clearance(const Eigen::Vector3d& p, double max_distance, bool unknown_is_obstacle) const;
};

}  // namespace qnav

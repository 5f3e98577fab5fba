#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <Eigen/Geometry>

#include "qnav/plugin/plugin.hpp"
#include "qnav/types/camera.hpp"
#include "qnav/types/image.hpp"
#include "qnav/types/pose.hpp"

namespace qnav {

enum class VoxelState { unknown, free, occupied };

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
  virtual double resolution() const = 0;
  // Bounds of everything observed so far (empty box before the first frame).
  virtual Eigen::AlignedBox3d known_bounds() const = 0;
  // Integrations so far; with changed_region() it lets consumers (frontier detection) update
  // incrementally instead of rescanning the whole map.
  virtual std::uint64_t update_count() const = 0;
  // The union of the regions changed by the integrations after `since` (an update_count()
  // value); all of known_bounds() when `since` is too old for the map to tell.
  virtual Eigen::AlignedBox3d changed_region(std::uint64_t since) const = 0;
};

}  // namespace qnav

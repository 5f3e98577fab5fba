#pragma once
// Simulator ground truth. It reaches the evaluator, and a plugin only when the plugin is
// registered as an oracle and its config says `oracle: true` (PluginContext::ground_truth is
// null otherwise). The navigation loop itself never reads it.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "qnav/types/image.hpp"
#include "qnav/types/pose.hpp"

namespace qnav {

struct ObjectInstance {
  int id = -1;
  std::string category;  // normalised category (see the simulator's category table)
  std::string model;     // source model id, e.g. "Scopia#bed1"
  Eigen::AlignedBox3d box;
};

// A top-down picture of the scene: pixel (u, v) shows world (origin.x + u*res, origin.y + (rows-1-v)*res).
struct TopDownMap {
  ImageRGB image;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  double resolution = 0.05;
};

class GroundTruth {
 public:
  virtual ~GroundTruth();
  // All object instances of the current scene.
  virtual const std::vector<ObjectInstance>& instances() const = 0;
  virtual const ObjectInstance* instance(int id) const;
  // The goal of the current episode.
  virtual int goal_instance() const = 0;
  // Pixels of instance `id` in the camera image taken at `pose` (occlusion-aware).
  virtual int visible_pixels(int id, const Pose& pose) const = 0;
  // The instance id of every pixel of the camera image taken at `pose` (-1: background), the
  // size of the camera image: what a simulated detector turns into detections. Empty when the
  // environment cannot render one (the default).
  virtual InstanceImage instance_image(const Pose& pose) const;
  // The same for the current episode's goal image I_g. Empty by default.
  virtual InstanceImage goal_instance_image() const;
  // The noise-free depth image the camera would take at `pose` (z-depth, as observations;
  // +Inf where no surface is within the sensor's range): what an oracle of the information
  // gain sees. Empty when the environment cannot render one (the default).
  virtual DepthImage depth_image(const Pose& pose) const;
  // Distance from `p` to the nearest surface of the scene, metres.
  virtual double clearance(const Eigen::Vector3d& p) const = 0;
  // Distance from `p` to the goal instance's box, metres (the success distance's measure).
  double distance_to_instance(int id, const Eigen::Vector3d& p) const;
  // The shortest collision-free path (true geometry inflated by the body radius) from `from` to
  // the nearest success pose of the current goal; empty if unreachable. Last point: the pose.
  virtual std::vector<Eigen::Vector3d> optimal_path(const Eigen::Vector3d& from) const = 0;
  // Yaw from which the success pose at `p` sees the goal instance.
  virtual double success_yaw(const Eigen::Vector3d& p) const = 0;
  virtual TopDownMap top_down_map() const = 0;
  // Minimum visible pixels for "the instance appears in the observation".
  virtual int min_visible_pixels() const = 0;
  // The free space of the current scene that `from` can reach (voxel centres at the map
  // resolution, between the floor and the ceiling): the denominator of the exploration
  // benchmark's explored fraction. Empty when the environment cannot tell.
  virtual std::vector<Eigen::Vector3d> explorable_space(const Eigen::Vector3d& from) const;
};

}  // namespace qnav

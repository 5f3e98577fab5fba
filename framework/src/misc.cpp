// Out-of-line destructors (one typeinfo per interface for every plugin library) and the small
// value types.
#include <cmath>

#include "qnav/abi.hpp"
#include "qnav/error.hpp"
#include "qnav/pipeline.hpp"
#include "qnav/types/camera.hpp"
#include "qnav/types/pose.hpp"
#include "qnav/types/trajectory.hpp"

#ifndef QNAV_VERSION_STRING
#define QNAV_VERSION_STRING "0.0.0"
#endif

namespace qnav {

int abi_version() { return QNAV_ABI_VERSION; }
const char* version_string() { return QNAV_VERSION_STRING; }

Error::~Error() = default;
ConfigError::~ConfigError() = default;
PluginError::~PluginError() = default;

Plugin::~Plugin() = default;
Environment::~Environment() = default;
OccupancyMap::~OccupancyMap() = default;
Detector::~Detector() = default;
ObservationEncoder::~ObservationEncoder() = default;
ObjectEncoder::~ObjectEncoder() = default;
LabelEncoder::~LabelEncoder() = default;
FeatureMatcher::~FeatureMatcher() = default;
NodeGenerator::~NodeGenerator() = default;
SelectionPolicy::~SelectionPolicy() = default;
TrajectoryPlanner::~TrajectoryPlanner() = default;
StopCriterion::~StopCriterion() = default;

double Pose::yaw() const {
  const Eigen::Vector3d x = orientation * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

Pose Pose::from_position_yaw(const Eigen::Vector3d& p, double yaw) {
  Pose pose;
  pose.position = p;
  pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return pose;
}

CameraModel CameraModel::from_fov(int width, int height, double hfov_deg, double vfov_deg) {
  constexpr double kDegToRad = M_PI / 180.0;
  CameraModel c;
  c.width = width;
  c.height = height;
  // Full FOV spans the image edges: fx = (W/2) / tan(hfov/2).
  c.fx = 0.5 * width / std::tan(0.5 * hfov_deg * kDegToRad);
  c.fy = 0.5 * height / std::tan(0.5 * vfov_deg * kDegToRad);
  c.cx = 0.5 * width - 0.5;
  c.cy = 0.5 * height - 0.5;
  return c;
}

double Trajectory::length() const {
  double len = 0.0;
  for (size_t i = 1; i < samples.size(); ++i) len += (samples[i].position - samples[i - 1].position).norm();
  return len;
}

}  // namespace qnav

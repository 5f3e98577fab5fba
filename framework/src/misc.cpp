// Out-of-line destructors (one typeinfo per interface for every plugin library) and the small
// value types.
#include <cctype>
#include <cmath>

#include "qnav/abi.hpp"
#include "qnav/error.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/image_io.hpp"
#include "qnav/pipeline.hpp"
#include "qnav/types/camera.hpp"
#include "qnav/types/label.hpp"
#include "qnav/types/pose.hpp"
#include "qnav/types/trajectory.hpp"

#ifndef QNAV_VERSION_STRING
#define QNAV_VERSION_STRING "0.0.0"
#endif

namespace qnav {

const std::vector<std::string>& coco80_labels() {
  static const std::vector<std::string> labels = {
      "person",         "bicycle",    "car",           "motorcycle",    "airplane",     "bus",           "train",
      "truck",          "boat",       "traffic light", "fire hydrant",  "stop sign",    "parking meter", "bench",
      "bird",           "cat",        "dog",           "horse",         "sheep",        "cow",           "elephant",
      "bear",           "zebra",      "giraffe",       "backpack",      "umbrella",     "handbag",       "tie",
      "suitcase",       "frisbee",    "skis",          "snowboard",     "sports ball",  "kite",          "baseball bat",
      "baseball glove", "skateboard", "surfboard",     "tennis racket", "bottle",       "wine glass",    "cup",
      "fork",           "knife",      "spoon",         "bowl",          "banana",       "apple",         "sandwich",
      "orange",         "broccoli",   "carrot",        "hot dog",       "pizza",        "donut",         "cake",
      "chair",          "couch",      "potted plant",  "bed",           "dining table", "toilet",        "tv",
      "laptop",         "mouse",      "remote",        "keyboard",      "cell phone",   "microwave",     "oven",
      "toaster",        "sink",       "refrigerator",  "book",          "clock",        "vase",          "scissors",
      "teddy bear",     "hair drier", "toothbrush"};
  return labels;
}

std::string normalized_label(const std::string& label) {
  std::string out;
  bool blank = false;
  for (char ch : label) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isspace(c) || ch == '_') {
      blank = !out.empty();
      continue;
    }
    if (blank) out += ' ';
    blank = false;
    out += static_cast<char>(std::tolower(c));
  }
  return out;
}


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

GroundTruth::~GroundTruth() = default;

std::vector<Eigen::Vector3d> GroundTruth::explorable_space(const Eigen::Vector3d&) const { return {}; }
InstanceImage GroundTruth::instance_image(const Pose&) const { return {}; }
InstanceImage GroundTruth::goal_instance_image() const { return {}; }
DepthImage GroundTruth::depth_image(const Pose&) const { return {}; }

const ObjectInstance* GroundTruth::instance(int id) const {
  for (const auto& i : instances())
    if (i.id == id) return &i;
  return nullptr;
}

double GroundTruth::distance_to_instance(int id, const Eigen::Vector3d& p) const {
  const ObjectInstance* inst = instance(id);
  if (!inst) throw Error("ground truth: no object instance " + std::to_string(id));
  return inst->box.exteriorDistance(p);
}

ImageRGB Environment::goal_image(const Episode& episode, const std::filesystem::path& dataset_dir) {
  return read_image_rgb(dataset_dir / episode.goal_image);
}

Observation Environment::observe_at(const Pose&) {
  throw Error("environment '" + dataset_name() + "' cannot render a view at an arbitrary pose (observe_at)");
}

std::vector<Episode> Environment::generate_episodes(const DatasetRequest&) {
  throw Error("environment '" + dataset_name() + "' cannot generate episodes");
}

const char* to_string(Difficulty d) {
  switch (d) {
    case Difficulty::easy: return "easy";
    case Difficulty::medium: return "medium";
    case Difficulty::hard: return "hard";
  }
  return "?";
}

Difficulty difficulty_from_string(const std::string& s) {
  if (s == "easy") return Difficulty::easy;
  if (s == "medium") return Difficulty::medium;
  if (s == "hard") return Difficulty::hard;
  throw Error("unknown difficulty '" + s + "' (expected easy, medium or hard)");
}

bool difficulty_of(double d, Difficulty& out) {
  // Paper, "Episode Settings": Easy 1.5-4.5 m, Medium 4.5-7 m, Hard > 7 m (Euclidean).
  if (d < 1.5) return false;
  out = d < 4.5 ? Difficulty::easy : d < 7.0 ? Difficulty::medium : Difficulty::hard;
  return true;
}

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

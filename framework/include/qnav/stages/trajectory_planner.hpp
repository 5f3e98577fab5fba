#pragma once
#include "qnav/plugin/plugin.hpp"
#include "qnav/types/action_node.hpp"
#include "qnav/types/pose.hpp"
#include "qnav/types/trajectory.hpp"

namespace qnav {

class OccupancyMap;

// Start state of a plan: pose plus current velocity for a smooth continuation.
struct PlannerStart {
  Pose pose;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
};

// Turns a selected viewpoint into a flyable reference (paper: hybrid A* + cubic B-spline, Eq. 5).
class TrajectoryPlanner : public Plugin {
 public:
  static constexpr const char* kStageName = "trajectory_planner";
  ~TrajectoryPlanner() override;
  // An empty trajectory means no safe plan was found.
  virtual Trajectory plan(const PlannerStart& start, const Viewpoint& goal, const OccupancyMap& map) = 0;
};

}  // namespace qnav

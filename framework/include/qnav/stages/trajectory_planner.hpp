#pragma once
#include "qnav/plugin/plugin.hpp"
#include "qnav/types/action_node.hpp"
#include "qnav/types/pose.hpp"
#include "qnav/types/trajectory.hpp"

namespace qnav {

class OccupancyMap;

struct PlannerInput {
  Pose start;
  // The vehicle's state at the start (the end of the last execution): planners that continue
  // a moving drone (commit_time > 0) start their reference from it.
  Eigen::Vector3d start_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d start_acceleration = Eigen::Vector3d::Zero();
  double start_yaw_rate = 0.0;
  Viewpoint goal;
  const OccupancyMap* map = nullptr;  // null if the pipeline has no map
};

// Turns a selected viewpoint into a flyable reference (paper: hybrid A* + cubic B-spline, Eq. 5).
class TrajectoryPlanner : public Plugin {
 public:
  static constexpr const char* kStageName = "trajectory_planner";
  ~TrajectoryPlanner() override;
  virtual void reset() {}
  // An empty trajectory means no safe plan was found.
  virtual Trajectory plan(const PlannerInput& input) = 0;
};

}  // namespace qnav

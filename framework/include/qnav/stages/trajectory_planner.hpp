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
  // While the vehicle flies `flying` (the last plan()'s result), after each of its frames has been
  // integrated into `map` (`elapsed` seconds into the flight): false takes control back at once,
  // for a new obstacle on the part still to be flown; the next plan() then starts from the
  // vehicle's state at that frame, possibly moving. The default flies every reference to its end
  // (or commit time), as a planner that cannot start from a moving state must.
  virtual bool still_clear(const Trajectory& /*flying*/, double /*elapsed*/, const OccupancyMap* /*map*/) {
    return true;
  }
};

}  // namespace qnav

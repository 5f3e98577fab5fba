#pragma once
// The navigation loop (DESIGN.md, "Data through one episode"). It sees only observations,
// poses and the goal image: never ground truth. Oracle plugins get ground truth through their
// own PluginContext, not through this loop.
#include <string>
#include <vector>

#include "qnav/evaluation/episode_record.hpp"
#include "qnav/pipeline.hpp"

namespace qnav {

struct NavigationOutcome {
  Termination termination = Termination::step_limit;
  std::string reason;
  int steps = 0;
  int frames = 0;
  double path_length = 0.0;
  Observation final_observation;
  std::vector<Eigen::Vector3d> trajectory;
};

struct NavigatorOptions {
  int step_limit = 150;
  int max_planning_failures = 5;  // consecutive decisions without a trajectory
  int reselections = 5;           // nodes tried per decision when the planner finds no path
};

// Runs one episode with the pipeline's stages. Exceptions from plugins propagate (the
// evaluator records them and goes on).
NavigationOutcome navigate(Pipeline& pipeline, const Episode& episode, const ImageRGB& goal_image,
                           const NavigatorOptions& options);

}  // namespace qnav

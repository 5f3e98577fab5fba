#pragma once
// The ground truth that tests hand to oracle plugins and the evaluator: it knows `objects`,
// says `goal` is the goal, that every instance shows `pixels` pixels from every pose, that the
// scene is 1 m from any point, and nothing else. A test sets the members or overrides what it
// exercises (a depth render, an instance image, a path to the goal) and leaves the rest.
#include <vector>

#include "qnav/ground_truth.hpp"

namespace qnav::test {

class StubGroundTruth : public GroundTruth {
 public:
  const std::vector<ObjectInstance>& instances() const override { return objects; }
  int goal_instance() const override { return goal; }
  int visible_pixels(int, const Pose&) const override { return pixels; }
  double clearance(const Eigen::Vector3d&) const override { return 1.0; }
  std::vector<Eigen::Vector3d> optimal_path(const Eigen::Vector3d&) const override { return {}; }
  double success_yaw(const Eigen::Vector3d&) const override { return 0.0; }
  TopDownMap top_down_map() const override { return {}; }
  int min_visible_pixels() const override { return min_pixels; }

  std::vector<ObjectInstance> objects;
  int goal = -1;
  int pixels = 0;
  int min_pixels = 150;
};

}  // namespace qnav::test

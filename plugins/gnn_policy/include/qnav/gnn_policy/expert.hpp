#pragma once
// The privileged expert the learned policy first imitates (trainer only: it reads simulator
// ground truth, which the policy never sees). Its cost for action node V_i is the flight to
// the node plus the true shortest path from it to the goal's success region,
//   c_i = D_i + d*(V_i)   (+ a turn term once V_i is inside the success region),
// so it prefers the node that lies furthest along the way to the goal; its label is the soft
// distribution softmax(-(c_i - min c) / temperature), which tells the policy how much worse
// each other node is rather than only which one is best.
#include <vector>

#include "qnav/ground_truth.hpp"
#include "qnav/types/action_node.hpp"
#include "qnav/types/pose.hpp"

namespace qnav::gnn {

// Length of the true shortest path from `p` to the goal's success region, metres; +inf when
// the region cannot be reached from p.
double true_distance(const GroundTruth& truth, const Eigen::Vector3d& p);

// c_i per node (+inf for a node from which the goal cannot be reached). A node whose true path
// to the success region is under 0.25 m (inside it) pays `turn_cost` metres per radian between
// its yaw and the yaw that sees the goal.
std::vector<double> expert_costs(const std::vector<ActionNode>& nodes, const Pose& pose, const GroundTruth& truth,
                                 double turn_cost = 0.5);

// softmax(-(c - min c) / temperature) over the finite costs (0 for infinite ones); empty when
// no cost is finite.
std::vector<float> expert_distribution(const std::vector<double>& costs, double temperature);

}  // namespace qnav::gnn

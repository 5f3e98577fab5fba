#include "qnav/gnn_policy/expert.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace qnav::gnn {

double true_distance(const GroundTruth& truth, const Eigen::Vector3d& p) {
  const auto path = truth.optimal_path(p);
  if (path.empty()) return std::numeric_limits<double>::infinity();
  double length = 0.0;
  for (size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

std::vector<double> expert_costs(const std::vector<ActionNode>& nodes, const Pose& pose, const GroundTruth& truth,
                                 double turn_cost) {
  std::vector<double> costs;
  costs.reserve(nodes.size());
  for (const ActionNode& n : nodes) {
    const double D = n.path_length >= 0 ? n.path_length : (n.viewpoint.position - pose.position).norm();
    const double rest = true_distance(truth, n.viewpoint.position);
    double c = D + rest;
    // At the success region's edge a node still has to look at the goal to count.
    if (std::isfinite(rest) && rest < 0.25) {
      const double want = truth.success_yaw(n.viewpoint.position);
      c += turn_cost * std::abs(std::atan2(std::sin(n.viewpoint.yaw - want), std::cos(n.viewpoint.yaw - want)));
    }
    costs.push_back(c);
  }
  return costs;
}

std::vector<float> expert_distribution(const std::vector<double>& costs, double temperature) {
  double best = std::numeric_limits<double>::infinity();
  for (double c : costs) best = std::min(best, c);
  if (!std::isfinite(best)) return {};
  const double t = std::max(temperature, 1e-6);
  std::vector<double> w(costs.size(), 0.0);
  double sum = 0.0;
  for (size_t i = 0; i < costs.size(); ++i)
    if (std::isfinite(costs[i])) sum += w[i] = std::exp(-(costs[i] - best) / t);
  std::vector<float> p(costs.size());
  for (size_t i = 0; i < costs.size(); ++i) p[i] = static_cast<float>(w[i] / sum);
  return p;
}

}  // namespace qnav::gnn

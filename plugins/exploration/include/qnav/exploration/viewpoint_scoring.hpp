#pragma once
// The weights of Eq. 3 (exploration) and Eq. 4 (object inspection):
//   S(V_i) = λ_IG·IG_i + λ_yaw·|Δψ_i| − λ_path·D_i     and     S(V_i) = λ_cov·Cov_i + λ_yaw·|Δψ_i| − λ_path·D_i.
namespace qnav::exploration {

struct ViewpointWeights {
  double lambda_ig = 1.0, lambda_cov = 1.0, lambda_yaw = 0.3, lambda_path = 0.1;
  double exploration(double ig, double yaw_change, double path) const {
    return lambda_ig * ig + lambda_yaw * yaw_change - lambda_path * path;
  }
  double inspection(double cov, double yaw_change, double path) const {
    return lambda_cov * cov + lambda_yaw * yaw_change - lambda_path * path;
  }
};

}  // namespace qnav::exploration

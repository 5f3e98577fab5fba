#pragma once
// The weights of Eq. 3 (exploration) and Eq. 4 (object inspection):
//   S(V_i) = λ_IG·IG_i + λ_yaw·|Δψ_i| − λ_path·D_i     and     S(V_i) = λ_cov·Cov_i + λ_yaw·|Δψ_i| − λ_path·D_i.
// `discounted` replaces Eq. 3's path term by a discount of the gain,
//   S(V_i) = λ_IG·IG_i·exp(−λ_discount·D_i) + λ_yaw·|Δψ_i|,
// the utility of González-Baños and Latombe's next-best-view exploration ("Navigation
// strategies for exploring indoor environments", IJRR 2002): a subtracted λ_path·D moves every
// score by the same amount per metre, whatever the gain, so a far viewpoint that sees a little
// more still wins; a discount takes a share of the gain per metre, so the far one must see
// e^(λ_discount·ΔD) times as much (docs/exploration.md, "The exploration utility").
#include <cmath>

namespace qnav::exploration {

struct ViewpointWeights {
  double lambda_ig = 1.0, lambda_cov = 1.0, lambda_yaw = 0.3, lambda_path = 0.1;
  bool discounted = false;
  double lambda_discount = 0.1;
  double exploration(double ig, double yaw_change, double path) const {
    if (discounted) return lambda_ig * ig * std::exp(-lambda_discount * path) + lambda_yaw * yaw_change;
    return lambda_ig * ig + lambda_yaw * yaw_change - lambda_path * path;
  }
  double inspection(double cov, double yaw_change, double path) const {
    return lambda_cov * cov + lambda_yaw * yaw_change - lambda_path * path;
  }
};

}  // namespace qnav::exploration

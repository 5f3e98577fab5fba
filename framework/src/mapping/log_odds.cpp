#include "qnav/mapping/log_odds.hpp"

namespace qnav {

ParamList occupancy_model_params() {
  return {
      param<double>("resolution", 0.1, "voxel size, m (base.yaml: ${map.resolution})").range(0.01, 2.0),
      param<double>("max_range", 4.5, "readings are integrated up to this range, m").range(0.1, 50),
      param<double>("p_hit", 0.65, "occupancy probability of a hit").range(0.5, 1.0),
      param<double>("p_miss", 0.35, "occupancy probability of a pass-through").range(0.0, 0.5),
      param<double>("clamp_min", 0.12, "lower clamping probability").range(0.0, 0.5),
      param<double>("clamp_max", 0.97, "upper clamping probability (OctoMap's default; FUEL uses 0.90)").range(0.5, 1.0),
      param<int>("pixel_stride", 1, "use every n-th pixel in each direction").range(1, 16),
  };
}

}  // namespace qnav

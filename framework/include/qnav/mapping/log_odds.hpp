#pragma once
// The occupancy model every map backend shares (FUEL's: p_hit 0.65, p_miss 0.35, clamping
// 0.12-0.97, range 4.5 m): its parameters, declared once so the backends cannot drift apart.
#include "qnav/config/params.hpp"

namespace qnav {

// resolution, max_range, p_hit, p_miss, clamp_min, clamp_max, pixel_stride.
ParamList occupancy_model_params();

}  // namespace qnav

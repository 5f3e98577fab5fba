#pragma once
// The occupancy model every map backend shares: its parameters, declared once so the backends
// cannot drift apart. p_hit 0.65, p_miss 0.35 and the 4.5 m range are FUEL's; the clamping
// bounds 0.12-0.97 are OctoMap's defaults (0.1192-0.971). FUEL clamps at 0.12-0.90, which lets
// an occupied voxel turn free after fewer misses (moving obstacles, depth noise); set
// `clamp_max: 0.90` in the map's YAML to fly FUEL's model. The measured results of this
// project used 0.97.
#include "qnav/config/params.hpp"

namespace qnav {

// resolution, max_range, p_hit, p_miss, clamp_min, clamp_max, pixel_stride.
ParamList occupancy_model_params();

}  // namespace qnav

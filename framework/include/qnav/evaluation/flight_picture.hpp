#pragma once
// The speed/acceleration-over-time picture of one episode (eval.flight_pictures): the vehicle's
// speed and acceleration (solid) and the references' (thin) against flight time, with the
// limits v_max and a_max as dashed lines, so a reader sees where a planner asks for more than
// the vehicle may do, and where tracking overshoots.
#include <vector>

#include "qnav/types/image.hpp"
#include "qnav/types/trajectory.hpp"

namespace qnav {

// Two stacked panels (speed above, acceleration below), `width` x `height` pixels. An empty
// telemetry gives an empty image.
ImageRGB draw_flight_picture(const std::vector<TelemetrySample>& telemetry, double v_max, double a_max,
                             int width = 900, int height = 500);

}  // namespace qnav

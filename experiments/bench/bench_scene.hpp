#pragma once
// The scene every stage benchmark runs on: the first test apartment (seed 900000) with its
// renderer, and a recorded flight through it (frames rendered once, then replayed).
#include <vector>

#include "qnav/sim/apartment_generator.hpp"
#include "qnav/sim/renderer.hpp"
#include "qnav/types/camera.hpp"
#include "qnav/types/image.hpp"
#include "qnav/types/pose.hpp"

namespace qnav::bench {

const sim::FurnitureCatalog& catalog();
const sim::Scene& scene();
const sim::Renderer& renderer();
CameraModel camera();  // the paper's 256x256, 90°x90° camera

struct Frame {
  Pose pose;
  DepthImage depth;
};
// A flight through every room: at a collision-free point near each room's centre at 1.2 m,
// eight frames turning 45° each; rooms in the order the floor plan lists them.
const std::vector<Frame>& recorded_flight();

}  // namespace qnav::bench

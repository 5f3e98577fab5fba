#pragma once
// The online 3D occupancy grid with the action nodes (paper, Fig. 2 middle row): occupied
// voxels ray-cast from an oblique view above the scene (ceiling cut away, coloured by height,
// shaded by face), the action nodes as red spheres (the chosen one larger, with its viewing
// direction), the flown path in black and the drone in green. Built only from the map and the
// loop's own data (and the memory graph): no ground truth.
#include <vector>

#include "qnav/stages/occupancy_map.hpp"
#include "qnav/types/action_node.hpp"
#include "qnav/types/image.hpp"
#include "qnav/types/pose.hpp"

namespace qnav {

struct MapPictureOptions {
  int width = 720, height = 540;
  double cut_height = 2.4;       // voxels above this world z are not drawn (the ceiling), m
  double elevation_deg = 55.0;   // view direction above the horizontal
  double azimuth_deg = -60.0;    // view direction around z
  double node_radius = 0.12;     // spheres, m
};

class MemoryGraph;

// With `tour` (a policy's plan, SelectionPolicy::planned_tour), the planned order is drawn
// as orange legs from the drone through the viewpoints, numbered from 1.
// With `memory`, the memory graph is drawn over the map: observation nodes as blue dots with
// their temporal edges, object nodes as wireframe boxes coloured from grey (unlike the goal
// object) to red (like it), labelled when similar, and object–observation edges as thin lines.
ImageRGB draw_map_picture(const OccupancyMap& map, const std::vector<ActionNode>& nodes, int chosen,
                          const std::vector<Eigen::Vector3d>& path, const Pose& pose,
                          const MapPictureOptions& options = {}, const MemoryGraph* memory = nullptr,
                          const std::vector<Viewpoint>* tour = nullptr);

}  // namespace qnav

#pragma once
// Adding simple textured primitives (boxes, quads) to a TriMesh, for walls, floors, ceilings.
#include "qnav/sim/mesh.hpp"

namespace qnav::sim {

// Index of a material (appended if new) with the given texture or plain colour.
int add_material(TriMesh& mesh, const std::string& name, const Eigen::Vector3f& colour,
                 std::shared_ptr<const Texture> texture);
// An axis-aligned box; UVs are world metres divided by `tile` so textures repeat in place.
void add_box(TriMesh& mesh, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, int material, float tile,
             int instance = -1);
// A horizontal rectangle at height z, facing up (`up`) or down.
void add_horizontal_quad(TriMesh& mesh, const Eigen::Vector2f& lo, const Eigen::Vector2f& hi, float z, bool up,
                         int material, float tile);

}  // namespace qnav::sim

#pragma once
// Placing catalog furniture in the rooms of a scene.
#include <random>

#include "qnav/sim/apartment_generator.hpp"

namespace qnav::sim {

// Furnishes every room of `scene` by its type (category_table.hpp): wall-backed and
// free-standing pieces without intersections and clear of doorways, small objects on tops,
// and some obstacles at flying height (pendant lamps, wall shelves). Adds one SceneInstance
// per placed model and its triangles to scene.mesh.
void furnish(Scene& scene, const ApartmentOptions& options, const FurnitureCatalog& catalog, std::mt19937_64& rng);

}  // namespace qnav::sim

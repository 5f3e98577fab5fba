#pragma once
// Furnished multi-room apartments built from Sweet Home 3D furniture (the benchmark's scenes;
// the paper uses Matterport3D, which is not available here).
#include <cstdint>
#include <memory>

#include "qnav/sim/furniture_catalog.hpp"
#include "qnav/sim/scene.hpp"

namespace qnav::sim {

struct ApartmentOptions {
  int min_rooms = 3, max_rooms = 8;
  double min_area = 40.0, max_area = 150.0;  // m^2
  double min_ceiling = 2.5, max_ceiling = 3.2;
  double door_width_min = 0.9, door_width_max = 1.1, door_height = 2.1;
  double wall_thickness = 0.1;
  double min_room_side = 2.4;
  double hanging_probability = 0.5;  // chance a room gets one obstacle at flying height
  double on_top_probability = 0.6;   // chance a table / desk / shelf top carries a small object
};

// Builds the apartment of `seed` (deterministic: same seed, same scene). `textures_jar` is
// Sweet Home 3D's jar with the floor and wall textures ("" = untextured floors and walls).
Scene build_apartment(const std::string& scene_id, std::uint64_t seed, const ApartmentOptions& options,
                      const FurnitureCatalog& catalog, const std::filesystem::path& textures_jar);

// /usr/share/sweethome3d/sweethome3d.jar if present, else "".
std::filesystem::path default_textures_jar();

}  // namespace qnav::sim

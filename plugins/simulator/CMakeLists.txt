# libqnav_simulator: scenes (Sweet Home 3D furniture, floor plans, GLB/JSON files), the Embree
# RGB-D renderer, quadrotor flight with continuous collision checks, the true-geometry map and
# episode generation. A shared library (not a plugin) used by the environment plugins
# `apartment` and `scene_file`, and by tests and benchmarks.
add_library(qnav_simulator SHARED
  src/mesh.cpp
  src/mesh_builder.cpp
  src/zip_archive.cpp
  src/properties.cpp
  src/furniture_catalog.cpp
  src/category_table.cpp
  src/floor_plan.cpp
  src/furnishing.cpp
  src/apartment_generator.cpp
  src/parallel_ranges.cpp
  src/renderer.cpp
  src/scene_io.cpp
  src/true_map.cpp
  src/flight.cpp
  src/sim_environment.cpp
  src/episode_generator.cpp)
target_include_directories(qnav_simulator PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(qnav_simulator
  PUBLIC qnav
  PRIVATE embree assimp::assimp PkgConfig::LIBZIP opencv_core opencv_imgproc opencv_imgcodecs
          nlohmann_json::nlohmann_json Threads::Threads qnav_warnings)
set_target_properties(qnav_simulator PROPERTIES INSTALL_RPATH "$ORIGIN")
install(TARGETS qnav_simulator LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The renderer's ray directions and shading repeat the Eigen expressions they replaced operation
# for operation (renderer.cpp): no fused multiply-adds, whatever -march a user builds with.
set_source_files_properties(src/renderer.cpp PROPERTIES COMPILE_OPTIONS
  "$<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-ffp-contract=off>")

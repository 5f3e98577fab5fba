# libqnav_exploration: frontiers (incremental voxels, PCL Euclidean clustering, PCA split),
# cylindrical viewpoint sampling, occlusion-aware visibility (IG of Eq. 3, Cov of Eq. 4), the
# safe A* path field, FUEL's global tour (open ATSP, local refinement), and the generators behind the node-generator plugins
# `frontier_viewpoints`, `frontier_centroids`, `object_viewpoints` and `nearest_frontier`.
# A shared library (not a plugin): benchmarks and tests call it directly. Only
# frontier_clustering.cpp includes PCL.
add_library(qnav_exploration SHARED
  src/frontier_voxels.cpp
  src/frontier_clustering.cpp
  src/cylinder_sampling.cpp
  src/visibility.cpp
  src/safe_path_field.cpp
  src/observation_nodes.cpp
  src/frontier_viewpoints.cpp
  src/atsp.cpp
  src/exploration_tour.cpp
  src/frontier_centroids.cpp
  src/object_viewpoints.cpp
  src/plugin_params.cpp)
target_include_directories(qnav_exploration PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(qnav_exploration SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(qnav_exploration PUBLIC qnav PRIVATE ${PCL_SEGMENTATION_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES} ${PCL_COMMON_LIBRARIES} qnav_warnings)
set_target_properties(qnav_exploration PROPERTIES INSTALL_RPATH "$ORIGIN")
install(TARGETS qnav_exploration LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/qnav DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

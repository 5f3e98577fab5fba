# libqnav: types, config, plugin registry, stage interfaces, pipeline, navigation loop,
# evaluator. It knows no plugin by name; plugins are MODULE libraries loaded at run time.
# Shared, so that every plugin sees one registry and one typeinfo per interface.
add_library(qnav SHARED
  src/misc.cpp
  src/config/params.cpp
  src/config/config.cpp
  src/config/settings.cpp
  src/plugin/registry.cpp
  src/pipeline.cpp
  src/reference.cpp
  src/image_io.cpp
  src/episode_io.cpp
  src/dataset_check.cpp
  src/progress.cpp
  src/navigation/navigator.cpp
  src/navigation/node_commitment.cpp
  src/navigation/semantic_value.cpp
  src/memory/memory_graph.cpp
  src/memory/object_box.cpp
  src/memory/perception.cpp
  src/evaluation/episode_record.cpp
  src/evaluation/metrics.cpp
  src/evaluation/success.cpp
  src/evaluation/results_folder.cpp
  src/evaluation/evaluator.cpp
  src/evaluation/contact_map.cpp
  src/evaluation/workers.cpp
  src/evaluation/thread_share.cpp
  src/evaluation/shards.cpp
  src/evaluation/topdown_picture.cpp
  src/evaluation/flight_picture.cpp
  src/evaluation/map_picture.cpp
  src/evaluation/exploration.cpp
  src/evaluation/perception_matching.cpp
  src/evaluation/perception_report.cpp
  src/evaluation/paper_tables.cpp
  src/evaluation/results_table.cpp
  src/evaluation/paired_comparison.cpp
  src/planning/grid_search.cpp
  src/planning/time_parametrization.cpp
  src/planning/map_safety.cpp
  src/planning/reference_watch.cpp
  src/planning/geometric_route.cpp
  src/mapping/depth_endpoints.cpp
  src/mapping/occupancy_queries.cpp
  src/mapping/log_odds.cpp)
add_library(qnav::qnav ALIAS qnav)
target_include_directories(qnav PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(qnav
  PUBLIC Eigen3::Eigen yaml-cpp
  PRIVATE ${CMAKE_DL_LIBS} opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json qnav_warnings)
target_compile_features(qnav PUBLIC cxx_std_17)
# Configs: the build tree's libqnav reads the source tree's configs/, an installed one reads
# <datadir>/qnav/configs found relative to its own folder.
file(RELATIVE_PATH QNAV_LIB_TO_CONFIGS "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}"
     "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/qnav/configs")
target_compile_definitions(qnav PRIVATE
  QNAV_VERSION_STRING="${PROJECT_VERSION}"
  QNAV_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${QNAV_PLUGIN_SUBDIR}"
  QNAV_BUILD_LIB_DIR="${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}"
  QNAV_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs"
  QNAV_LIB_TO_CONFIGS="${QNAV_LIB_TO_CONFIGS}")
set_target_properties(qnav PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  INSTALL_RPATH "$ORIGIN")
install(TARGETS qnav EXPORT qnavTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/qnav DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

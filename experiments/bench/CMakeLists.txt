# Stage micro-benchmarks (Google Benchmark), one binary. Run: build/release/bin/qnav_bench
#   --benchmark_filter=map_integrate   to pick stages; counters report items_per_second and,
#   for per-decision stages, median_ms.
add_executable(qnav_bench bench_main.cpp bench_scene.cpp simulator_bench.cpp exploration_bench.cpp matcher_bench.cpp
  perception_bench.cpp memory_bench.cpp esdf_bench.cpp hybrid_astar_bench.cpp bspline_bench.cpp
  planning_pairs.cpp planner_bench.cpp policy_bench.cpp)
target_link_libraries(qnav_bench PRIVATE qnav_simulator qnav_exploration qnav_trajectory qnav_gnn qnav qnav_octomap benchmark::benchmark qnav_warnings opencv_core
  opencv_imgproc opencv_features2d)
# matcher_bench.cpp times the keypoint matchers' binary-descriptor search against OpenCV's.
target_include_directories(qnav_bench PRIVATE ${PROJECT_SOURCE_DIR}/plugins/orb_matcher)
add_dependencies(qnav_bench qnav_plugin_apartment qnav_plugin_octomap_map qnav_plugin_voxel_grid_map
  qnav_plugin_orb_matcher qnav_plugin_wordnet_label qnav_plugin_label_id qnav_plugin_centernet
  qnav_plugin_simulated_detector qnav_plugin_histogram_encoders qnav_plugin_frontier_viewpoints
  qnav_plugin_object_viewpoints qnav_plugin_memory_greedy qnav_plugin_bspline qnav_plugin_astar_follower)
target_compile_definitions(qnav_bench PRIVATE QNAV_BUILD_PLUGIN_DIR="${QNAV_PLUGIN_OUTPUT_DIR}"
  QNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

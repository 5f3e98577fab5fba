# GoogleTest suites through ctest. Labels: `fast` (seconds) and `slow` (builds, installs or
# flies episodes). `ctest -L fast` for the quick loop; the README command runs everything.
include(GoogleTest)

# Test-double plugins live in their own folders, never in the product's plugin folder.
set(QNAV_TEST_PLUGIN_ROOT "${CMAKE_CURRENT_BINARY_DIR}/test_plugins")
qnav_add_plugin(NAME test_stop SOURCES plugins/test_stop.cpp OUTPUT_DIRECTORY "${QNAV_TEST_PLUGIN_ROOT}/good" NO_INSTALL)
qnav_add_plugin(NAME test_oracle SOURCES plugins/test_oracle.cpp OUTPUT_DIRECTORY "${QNAV_TEST_PLUGIN_ROOT}/good" NO_INSTALL)
qnav_add_plugin(NAME test_stop_copy SOURCES plugins/test_stop.cpp OUTPUT_DIRECTORY "${QNAV_TEST_PLUGIN_ROOT}/shadow" NO_INSTALL)
qnav_add_plugin(NAME abi_mismatch SOURCES plugins/abi_mismatch.cpp OUTPUT_DIRECTORY "${QNAV_TEST_PLUGIN_ROOT}/abi" NO_INSTALL)
qnav_add_plugin(NAME undefined_symbol SOURCES plugins/undefined_symbol.cpp OUTPUT_DIRECTORY "${QNAV_TEST_PLUGIN_ROOT}/undefined" NO_INSTALL)
# A stop criterion that kills its worker once (sim/eval_scale_test.cpp), in a folder of its own.
qnav_add_plugin(NAME test_crash SOURCES plugins/test_crash.cpp OUTPUT_DIRECTORY "${QNAV_TEST_PLUGIN_ROOT}/crash" NO_INSTALL)
set(QNAV_TEST_PLUGINS qnav_plugin_test_stop qnav_plugin_test_oracle qnav_plugin_test_stop_copy
    qnav_plugin_abi_mismatch qnav_plugin_undefined_symbol)

add_executable(qnav_tests
  test_util.cpp
  config_test.cpp
  params_test.cpp
  settings_test.cpp
  registry_test.cpp
  pipeline_test.cpp
  cli_test.cpp
  docs_test.cpp
  orb_matcher_test.cpp
  matchers_test.cpp
  hamming_knn_test.cpp
  label_encoders_test.cpp
  metrics_test.cpp
  results_folder_test.cpp
  results_table_test.cpp
  table_cli_test.cpp
  paired_comparison_test.cpp
  perception_report_test.cpp
  success_test.cpp
  oracle_recognition_test.cpp
  oracle_gain_test.cpp
  memory/memory_graph_test.cpp
  memory/navigator_test.cpp
  memory/perception_plugins_test.cpp
  episode_io_test.cpp)
target_link_libraries(qnav_tests PRIVATE qnav qnav_warnings GTest::gtest_main nlohmann_json::nlohmann_json
  opencv_core opencv_imgproc opencv_features2d)
# hamming_knn_test.cpp checks the keypoint matchers' binary-descriptor search against OpenCV's.
target_include_directories(qnav_tests PRIVATE ${PROJECT_SOURCE_DIR}/plugins/orb_matcher)
target_include_directories(qnav_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")  # the shared test doubles (stub_ground_truth.hpp)
target_compile_definitions(qnav_tests PRIVATE
  QNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  QNAV_TEST_PLUGIN_ROOT="${QNAV_TEST_PLUGIN_ROOT}"
  QNAV_BUILD_PLUGIN_DIR="${QNAV_PLUGIN_OUTPUT_DIR}"
  QNAV_CLI="$<TARGET_FILE:qnav_cli>")
add_dependencies(qnav_tests ${QNAV_TEST_PLUGINS} qnav_cli qnav_plugin_orb_matcher qnav_plugin_feature_match_stop qnav_plugin_wordnet_label qnav_plugin_label_id
  qnav_plugin_simulated_detector qnav_plugin_histogram_encoders qnav_plugin_memory_greedy qnav_plugin_goal_object_stop
  qnav_plugin_centernet qnav_plugin_oracle)
gtest_discover_tests(qnav_tests PROPERTIES LABELS fast DISCOVERY_TIMEOUT 60)

# The out-of-tree plugin: install qnav into a scratch prefix, build examples/step_budget_stop
# against the installed package, and load it by `type:` through QNAV_PLUGIN_PATH.
add_test(NAME out_of_tree_plugin
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree_plugin.sh"
          "${PROJECT_BINARY_DIR}" "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/out_of_tree")
set_tests_properties(out_of_tree_plugin PROPERTIES LABELS slow TIMEOUT 600)

# Simulator suites: they link libqnav_simulator directly (it is a library, not a plugin).
# Tests that load the furniture catalogs or build apartments are labelled `slow`.
add_executable(qnav_sim_tests
  test_util.cpp
  sim/furniture_catalog_test.cpp
  sim/apartment_test.cpp
  sim/episodes_test.cpp
  sim/evaluation_test.cpp
  sim/map_agreement_test.cpp
  sim/ray_kernels_test.cpp
  sim/perception_report_test.cpp
  sim/eval_scale_test.cpp
  sim/train_policy_test.cpp)
target_link_libraries(qnav_sim_tests PRIVATE qnav_simulator qnav qnav_warnings GTest::gtest_main)
target_compile_definitions(qnav_sim_tests PRIVATE
  QNAV_TEST_PLUGIN_ROOT="${QNAV_TEST_PLUGIN_ROOT}"
  QNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  QNAV_BUILD_PLUGIN_DIR="${QNAV_PLUGIN_OUTPUT_DIR}"
  QNAV_CLI="$<TARGET_FILE:qnav_cli>")
add_dependencies(qnav_sim_tests qnav_plugin_apartment qnav_plugin_scene_file qnav_plugin_oracle
  qnav_plugin_greedy_score qnav_plugin_octomap_map qnav_plugin_nearest_frontier qnav_plugin_astar_follower
  qnav_plugin_orb_matcher qnav_plugin_feature_match_stop qnav_plugin_match_approach qnav_plugin_voxel_grid_map
  qnav_plugin_frontier_viewpoints qnav_plugin_frontier_centroids qnav_plugin_nearest_node)
# Worker processes, shards through GNU parallel, the time limit and a killed worker (sim/eval_scale_test.cpp).
add_dependencies(qnav_sim_tests qnav_plugin_test_crash)
# `qnav perception` on configs/methods/ours_greedy.yaml (sim/perception_report_test.cpp).
add_dependencies(qnav_sim_tests qnav_cli qnav_plugin_simulated_detector qnav_plugin_histogram_encoders
  qnav_plugin_wordnet_label qnav_plugin_object_viewpoints qnav_plugin_memory_greedy qnav_plugin_goal_object_stop)
# `qnav train` on configs/methods/ours.yaml (sim/train_policy_test.cpp).
add_dependencies(qnav_sim_tests qnav_gnn qnav_plugin_gnn_pointer)
gtest_discover_tests(qnav_sim_tests PROPERTIES LABELS slow DISCOVERY_TIMEOUT 60)
add_executable(qnav_sim_fast_tests test_util.cpp sim/fast/renderer_test.cpp sim/fast/collision_test.cpp sim/fast/scene_io_test.cpp sim/fast/grid_search_test.cpp sim/fast/parallel_ranges_test.cpp)
target_link_libraries(qnav_sim_fast_tests PRIVATE qnav_simulator qnav qnav_warnings GTest::gtest_main)
gtest_discover_tests(qnav_sim_fast_tests PROPERTIES LABELS fast DISCOVERY_TIMEOUT 60)

# Exploration: the occupancy-map backends on rendered frames, frontiers, visibility (IG, Cov),
# the safe A* and the node generators on hand-built maps.
add_executable(qnav_exploration_tests
  exploration/map_backends_test.cpp
  exploration/octomap_ray_walk_test.cpp
  exploration/frontier_test.cpp
  exploration/visibility_test.cpp
  exploration/path_field_test.cpp
  exploration/generators_test.cpp
  exploration/tour_test.cpp
  exploration/pictures_test.cpp)
target_link_libraries(qnav_exploration_tests PRIVATE qnav_exploration qnav_simulator qnav qnav_octomap qnav_warnings
  GTest::gtest_main)
# The octomap plugin's ray walk is tested against OctoMap's computeRayKeys (octomap_ray_walk_test.cpp),
# built as the plugin is (no fused multiply-adds).
set_source_files_properties(exploration/octomap_ray_walk_test.cpp PROPERTIES COMPILE_OPTIONS
  "$<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-ffp-contract=off>")
target_include_directories(qnav_exploration_tests PRIVATE ${PROJECT_SOURCE_DIR}/plugins/octomap_map)
target_compile_definitions(qnav_exploration_tests PRIVATE QNAV_BUILD_PLUGIN_DIR="${QNAV_PLUGIN_OUTPUT_DIR}")
add_dependencies(qnav_exploration_tests qnav_plugin_octomap_map qnav_plugin_voxel_grid_map qnav_plugin_frontier_viewpoints
  qnav_plugin_frontier_centroids qnav_plugin_object_viewpoints qnav_plugin_nearest_frontier qnav_plugin_nearest_node
  qnav_plugin_fuel_tour)
gtest_discover_tests(qnav_exploration_tests PROPERTIES LABELS fast DISCOVERY_TIMEOUT 60)

# CenterNet (plugins/centernet): the TF.js executor on tiny graphs the test writes, decoding,
# masks and pooling (fast), and the real model from scripts/models.sh on simulator renders,
# suite CenterNetRealModel (slow; fails, never skips, when the model is not installed).
add_executable(qnav_centernet_tests perception/centernet_test.cpp)
target_link_libraries(qnav_centernet_tests PRIVATE qnav_centernet qnav_simulator qnav qnav_warnings GTest::gtest_main
  nlohmann_json::nlohmann_json)
target_compile_definitions(qnav_centernet_tests PRIVATE QNAV_BUILD_PLUGIN_DIR="${QNAV_PLUGIN_OUTPUT_DIR}")
add_dependencies(qnav_centernet_tests qnav_plugin_centernet)
gtest_discover_tests(qnav_centernet_tests TEST_FILTER "-CenterNetRealModel.*" PROPERTIES LABELS fast DISCOVERY_TIMEOUT 60)
gtest_discover_tests(qnav_centernet_tests TEST_FILTER "CenterNetRealModel.*" PROPERTIES LABELS slow TIMEOUT 600
  DISCOVERY_TIMEOUT 60)

# The learned stop (plugins/siamese_stop): the network on hand-made features, checkpoints,
# training on synthetic separable features and the `siamese` plugin on a hand-filled memory graph.
add_executable(qnav_siamese_tests test_util.cpp perception/siamese_stop_test.cpp)
target_link_libraries(qnav_siamese_tests PRIVATE qnav_siamese qnav qnav_warnings GTest::gtest_main)
target_compile_definitions(qnav_siamese_tests PRIVATE QNAV_BUILD_PLUGIN_DIR="${QNAV_PLUGIN_OUTPUT_DIR}"
                                                  QNAV_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/perception/data")
target_include_directories(qnav_siamese_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
add_dependencies(qnav_siamese_tests qnav_plugin_siamese_stop qnav_plugin_orb_matcher)
gtest_discover_tests(qnav_siamese_tests PROPERTIES LABELS fast DISCOVERY_TIMEOUT 60)

# The learned action-node policy (plugins/gnn_policy): the graph it reads, the network,
# checkpoints, the expert, GAE, training steps on a synthetic problem and the plugin.
add_executable(qnav_gnn_tests test_util.cpp policy/gnn_policy_test.cpp)
target_link_libraries(qnav_gnn_tests PRIVATE qnav_gnn qnav qnav_warnings GTest::gtest_main)
target_compile_definitions(qnav_gnn_tests PRIVATE QNAV_BUILD_PLUGIN_DIR="${QNAV_PLUGIN_OUTPUT_DIR}")
target_include_directories(qnav_gnn_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
add_dependencies(qnav_gnn_tests qnav_plugin_gnn_pointer)
gtest_discover_tests(qnav_gnn_tests PROPERTIES LABELS fast DISCOVERY_TIMEOUT 60)

# The `torchscript` detector and feature matcher (plugins/torchscript_detector,
# plugins/torchscript_matcher) on small TorchScript models the test defines and saves itself.
add_executable(qnav_torchscript_tests test_util.cpp perception/torchscript_test.cpp)
target_link_libraries(qnav_torchscript_tests PRIVATE qnav qnav_warnings GTest::gtest_main ${TORCH_LIBRARIES})
target_include_directories(qnav_torchscript_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_include_directories(qnav_torchscript_tests SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_compile_definitions(qnav_torchscript_tests PRIVATE QNAV_BUILD_PLUGIN_DIR="${QNAV_PLUGIN_OUTPUT_DIR}")
add_dependencies(qnav_torchscript_tests qnav_plugin_torchscript_detector qnav_plugin_torchscript_matcher)
gtest_discover_tests(qnav_torchscript_tests PROPERTIES LABELS fast DISCOVERY_TIMEOUT 60)

# Trajectory generation (plugins/trajectory): the ESDF, kinodynamic hybrid A*, uniform cubic
# B-splines and their Ceres optimisation, on hand-built maps (a wall, a doorway, a cluttered room).
add_executable(qnav_planning_tests
  planning/map_safety_test.cpp
  planning/contact_map_test.cpp
  planning/reference_watch_test.cpp
  planning/time_parametrization_test.cpp
  planning/esdf_test.cpp
  planning/kinodynamic_astar_test.cpp
  planning/uniform_bspline_test.cpp
  planning/bspline_optimizer_test.cpp
  planning/planner_plugins_test.cpp)
target_link_libraries(qnav_planning_tests PRIVATE qnav_trajectory qnav qnav_warnings GTest::gtest_main)
target_include_directories(qnav_planning_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(qnav_planning_tests PRIVATE QNAV_BUILD_PLUGIN_DIR="${QNAV_PLUGIN_OUTPUT_DIR}")
add_dependencies(qnav_planning_tests qnav_plugin_bspline qnav_plugin_direct_velocity qnav_plugin_astar_follower)
gtest_discover_tests(qnav_planning_tests PROPERTIES LABELS fast DISCOVERY_TIMEOUT 60)

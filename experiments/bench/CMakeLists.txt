# Stage micro-benchmarks (Google Benchmark). Run: build/release/bin/qnav_bench
#   --benchmark_filter=render   to pick stages; counters report items_per_second.
add_executable(qnav_bench simulator_bench.cpp)
target_link_libraries(qnav_bench PRIVATE qnav_simulator qnav benchmark::benchmark qnav_warnings)
add_dependencies(qnav_bench qnav_plugin_apartment)
target_compile_definitions(qnav_bench PRIVATE QNAV_BUILD_PLUGIN_DIR="${QNAV_PLUGIN_OUTPUT_DIR}"
  QNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

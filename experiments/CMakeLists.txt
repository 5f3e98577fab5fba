add_subdirectory(qnav)
if(QNAV_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

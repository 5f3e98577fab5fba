cmake_minimum_required(VERSION 3.25)
# C is enabled because VTK (pulled in by PCL's segmentation component) looks for MPI::MPI_C.
project(qnav VERSION 0.1.0 DESCRIPTION "Quadrotor Instance-Specific Image-Goal Navigation" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(QNAV_BUILD_TESTS "Build the GoogleTest suites" ON)
option(QNAV_BUILD_BENCHMARKS "Build the Google Benchmark stage benchmarks" ON)

# ccache where available: the 2-core machines rebuild much faster with it.
find_program(QNAV_CCACHE ccache)
if(QNAV_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER "${QNAV_CCACHE}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${QNAV_CCACHE}")
endif()

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

# One layout for build and install trees: lib/libqnav.so, lib/qnav/plugins/*.so, bin/qnav.
# libqnav finds its plugin folder relative to its own location, so both trees work alike.
set(QNAV_PLUGIN_SUBDIR "${CMAKE_INSTALL_LIBDIR}/qnav/plugins")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(QNAV_PLUGIN_OUTPUT_DIR "${PROJECT_BINARY_DIR}/${QNAV_PLUGIN_SUBDIR}")

include(qnavDependencies)
include(qnavWarnings)
include(qnavPlugin)   # qnav_add_plugin(), the same helper the installed package offers

add_subdirectory(framework)
add_subdirectory(plugins)
add_subdirectory(experiments)
if(QNAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- installed CMake package: find_package(qnav) + qnav_add_plugin() out of tree ----
include(CMakePackageConfigHelpers)
install(EXPORT qnavTargets NAMESPACE qnav:: DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/qnav")
configure_package_config_file(cmake/qnavConfig.cmake.in "${PROJECT_BINARY_DIR}/qnavConfig.cmake"
  INSTALL_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/qnav")
write_basic_package_version_file("${PROJECT_BINARY_DIR}/qnavConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/qnavConfig.cmake" "${PROJECT_BINARY_DIR}/qnavConfigVersion.cmake"
  cmake/qnavPlugin.cmake cmake/qnavWarnings.cmake
  DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/qnav")
install(DIRECTORY configs/ DESTINATION "${CMAKE_INSTALL_DATADIR}/qnav/configs")

# Every package of the design card, found once for the whole tree (all are Debian packages;
# scripts/setup.sh installs them). Targets that need a package link it; nothing else does.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(octomap REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
find_package(Ceres REQUIRED)
# PCL's segmentation component drags in VTK, whose config names MPI::MPI_C: find MPI first.
find_package(MPI COMPONENTS C QUIET)
find_package(PCL REQUIRED COMPONENTS common search kdtree segmentation)
find_package(Torch REQUIRED)
find_package(embree 3 REQUIRED)
find_package(assimp REQUIRED)
find_package(Threads REQUIRED)
# Not on the design card: JSON for episode datasets and results (nlohmann-json3-dev), and
# reading the Sweet Home 3D .sh3f zip archives in place (libzip-dev).
find_package(nlohmann_json 3 REQUIRED)
# libzip's CMake config names its command-line tools, which Debian packages separately: use
# pkg-config instead. Target: PkgConfig::LIBZIP.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
if(QNAV_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
if(QNAV_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()

# octomap's config gives variables, not targets: wrap them so its headers count as system headers.
if(NOT TARGET qnav_octomap)
  add_library(qnav_octomap INTERFACE)
  target_include_directories(qnav_octomap SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(qnav_octomap INTERFACE ${OCTOMAP_LIBRARIES})
endif()

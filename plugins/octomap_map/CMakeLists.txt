qnav_add_plugin(NAME octomap_map SOURCES octomap_map.cpp LINK qnav_octomap)
# The ray walk repeats OctoMap's computeRayKeys arithmetic operation for operation (ray_walk.hpp):
# no fused multiply-adds, whatever -march a user builds with, or the keys could differ from the
# library's own.
set_source_files_properties(octomap_map.cpp PROPERTIES COMPILE_OPTIONS
  "$<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-ffp-contract=off>")

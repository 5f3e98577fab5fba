qnav_add_plugin(NAME voxel_grid_map SOURCES voxel_grid_map.cpp)

qnav_add_plugin(NAME octomap_map SOURCES octomap_map.cpp LINK qnav_octomap)

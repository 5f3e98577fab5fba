qnav_add_plugin(NAME scene_file SOURCES scene_file_environment.cpp LINK qnav_simulator)

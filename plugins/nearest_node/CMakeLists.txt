qnav_add_plugin(NAME nearest_node SOURCES nearest_node.cpp)

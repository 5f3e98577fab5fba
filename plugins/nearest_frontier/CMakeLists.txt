qnav_add_plugin(NAME nearest_frontier SOURCES nearest_frontier.cpp)

qnav_add_plugin(NAME goal_object_stop SOURCES goal_object_stop.cpp)

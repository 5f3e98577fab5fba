qnav_add_plugin(NAME label_id SOURCES label_id.cpp)

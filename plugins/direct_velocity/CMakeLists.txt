qnav_add_plugin(NAME direct_velocity SOURCES direct_velocity.cpp)

qnav_add_plugin(NAME match_approach SOURCES match_approach.cpp)

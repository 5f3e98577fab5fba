qnav_add_plugin(NAME memory_greedy SOURCES memory_greedy.cpp)

qnav_add_plugin(NAME greedy_score SOURCES greedy_score.cpp)

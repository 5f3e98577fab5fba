# The oracle agent: three plugins that read ground truth (declared oracles). Together they fly
# the optimal path and stop at the success pose: the end-to-end check of the metrics.
qnav_add_plugin(NAME oracle SOURCES oracle_goal.cpp oracle_path.cpp oracle_success.cpp)

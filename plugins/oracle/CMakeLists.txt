# The oracle plugins (declared oracles: they read ground truth). oracle_goal, oracle_path and
# oracle_success together fly the optimal path and stop at the success pose: the end-to-end
# check of the metrics. oracle_recognition is perfect recognition for exploration runs;
# oracle_gain chooses among the action nodes with the true information gain.
qnav_add_plugin(NAME oracle
                SOURCES oracle_goal.cpp oracle_path.cpp oracle_recognition.cpp oracle_success.cpp oracle_gain.cpp
                LINK qnav_exploration)

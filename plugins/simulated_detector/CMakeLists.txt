# The open-vocabulary detector of the full method, simulated from ground truth (an oracle).
qnav_add_plugin(NAME simulated_detector SOURCES simulated_detector.cpp)

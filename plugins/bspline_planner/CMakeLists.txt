qnav_add_plugin(NAME bspline SOURCES bspline_planner.cpp LINK qnav_trajectory)

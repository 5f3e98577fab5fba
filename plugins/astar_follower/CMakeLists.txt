qnav_add_plugin(NAME astar_follower SOURCES astar_follower.cpp)

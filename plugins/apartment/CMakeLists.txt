qnav_add_plugin(NAME apartment SOURCES apartment_environment.cpp LINK qnav_simulator)

qnav_add_plugin(NAME fuel_tour SOURCES fuel_tour.cpp LINK qnav_exploration)

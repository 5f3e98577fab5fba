# An out-of-tree qnav plugin: it needs only the installed qnav package.
cmake_minimum_required(VERSION 3.25)
project(step_budget_stop LANGUAGES CXX)

find_package(qnav 0.1 REQUIRED)

# Builds plugins/qnav_step_budget_stop.so in this build folder; point QNAV_PLUGIN_PATH there.
qnav_add_plugin(NAME step_budget_stop SOURCES step_budget_stop.cpp)

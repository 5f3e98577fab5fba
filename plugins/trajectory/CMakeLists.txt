# libqnav_trajectory: the paper's trajectory generation (Sec. V.B, after FUEL): an exact
# Euclidean signed distance field over the planning window, kinodynamic hybrid A* as the front
# end, uniform cubic B-splines and their optimisation in Ceres (Eq. 5 + an ESDF distance term),
# the feasibility pass and the yaw profile. A shared library (not a plugin): the planner plugins
# `bspline` and `direct_velocity`, the benchmarks and the tests call it directly. Only
# bspline_optimizer.cpp includes Ceres.
add_library(qnav_trajectory SHARED
  src/esdf.cpp
  src/kinodynamic_astar.cpp
  src/uniform_bspline.cpp
  src/bspline_optimizer.cpp
  src/bspline_feasibility.cpp
  src/yaw_profile.cpp)
target_include_directories(qnav_trajectory PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(qnav_trajectory PUBLIC qnav PRIVATE Ceres::ceres qnav_warnings)
set_target_properties(qnav_trajectory PROPERTIES INSTALL_RPATH "$ORIGIN")
install(TARGETS qnav_trajectory LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/qnav DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

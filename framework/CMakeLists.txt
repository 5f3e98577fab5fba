# libqnav: types, config, plugin registry, stage interfaces, pipeline. It knows no plugin by
# name; plugins are MODULE libraries loaded at run time. Shared, so that every plugin sees one
# registry and one typeinfo per interface.
add_library(qnav SHARED
  src/misc.cpp
  src/config/params.cpp
  src/config/config.cpp
  src/config/settings.cpp
  src/plugin/registry.cpp
  src/pipeline.cpp
  src/reference.cpp)
add_library(qnav::qnav ALIAS qnav)
target_include_directories(qnav PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(qnav PUBLIC Eigen3::Eigen yaml-cpp PRIVATE ${CMAKE_DL_LIBS} qnav_warnings)
target_compile_features(qnav PUBLIC cxx_std_17)
target_compile_definitions(qnav PRIVATE
  QNAV_VERSION_STRING="${PROJECT_VERSION}"
  QNAV_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${QNAV_PLUGIN_SUBDIR}"
  $<BUILD_INTERFACE:QNAV_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs">)
set_target_properties(qnav PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  INSTALL_RPATH "$ORIGIN")
install(TARGETS qnav EXPORT qnavTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/qnav DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

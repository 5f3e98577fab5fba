# qnav_add_plugin(NAME <name> SOURCES <src>... [LINK <target>...] [OUTPUT_DIRECTORY <dir>] [NO_INSTALL])
#
# Builds a qnav plugin: a MODULE library named qnav_<name>.so that links libqnav and is loaded
# at run time by the plugin registry (never linked into an executable). Inside the qnav tree
# it lands in the build's plugin folder; out of tree it lands in the caller's build folder
# (point QNAV_PLUGIN_PATH at it) unless OUTPUT_DIRECTORY says otherwise.
include_guard(GLOBAL)
function(qnav_add_plugin)
  cmake_parse_arguments(ARG "NO_INSTALL" "NAME;OUTPUT_DIRECTORY" "SOURCES;LINK" ${ARGN})
  if(NOT ARG_NAME OR NOT ARG_SOURCES)
    message(FATAL_ERROR "qnav_add_plugin: NAME and SOURCES are required")
  endif()
  set(target "qnav_plugin_${ARG_NAME}")
  add_library(${target} MODULE ${ARG_SOURCES})
  if(TARGET qnav::qnav)
    target_link_libraries(${target} PRIVATE qnav::qnav)
  else()
    target_link_libraries(${target} PRIVATE qnav)
  endif()
  if(TARGET qnav_warnings)
    target_link_libraries(${target} PRIVATE qnav_warnings)
  endif()
  if(ARG_LINK)
    target_link_libraries(${target} PRIVATE ${ARG_LINK})
  endif()
  set(out "${ARG_OUTPUT_DIRECTORY}")
  if(NOT out AND DEFINED QNAV_PLUGIN_OUTPUT_DIR)
    set(out "${QNAV_PLUGIN_OUTPUT_DIR}")
  elseif(NOT out)
    set(out "${CMAKE_CURRENT_BINARY_DIR}/plugins")
  endif()
  set_target_properties(${target} PROPERTIES
    PREFIX "" OUTPUT_NAME "qnav_${ARG_NAME}"
    LIBRARY_OUTPUT_DIRECTORY "${out}"
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN OFF
    INSTALL_RPATH "$ORIGIN/../..")
  if(NOT ARG_NO_INSTALL AND DEFINED QNAV_PLUGIN_SUBDIR)
    install(TARGETS ${target} LIBRARY DESTINATION "${QNAV_PLUGIN_SUBDIR}")
  endif()
endfunction()

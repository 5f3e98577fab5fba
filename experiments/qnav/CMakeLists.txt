# The `qnav` command. It links libqnav only: every stage comes from a plugin at run time.
add_executable(qnav_cli main.cpp cmd_plugins.cpp cmd_config.cpp cmd_docs.cpp cmd_run.cpp cli_util.cpp)
set_target_properties(qnav_cli PROPERTIES OUTPUT_NAME qnav INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
target_link_libraries(qnav_cli PRIVATE qnav qnav_warnings)
install(TARGETS qnav_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The `qnav` command. It links libqnav only: every stage comes from a plugin at run time.
add_executable(qnav_cli main.cpp cmd_plugins.cpp cmd_config.cpp cmd_docs.cpp cmd_run.cpp cmd_merge.cpp cmd_compare.cpp cmd_table.cpp cmd_perception.cpp cmd_train_stop.cpp cmd_train.cpp training_setup.cpp cli_util.cpp)
set_target_properties(qnav_cli PROPERTIES OUTPUT_NAME qnav INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
target_link_libraries(qnav_cli PRIVATE qnav qnav_warnings)
# `qnav table` reads the paper's numbers from the source tree unless --paper names a file.
target_compile_definitions(qnav_cli PRIVATE QNAV_PAPER_TABLES="${PROJECT_SOURCE_DIR}/data/paper_tables.yaml")
# `qnav train-stop` and `qnav train` open libqnav_siamese / libqnav_gnn (LibTorch inside) with dlopen, so the other commands
# start without LibTorch: only its headers here, and the library built first.
target_include_directories(qnav_cli PRIVATE $<TARGET_PROPERTY:qnav_siamese,INTERFACE_INCLUDE_DIRECTORIES>
  $<TARGET_PROPERTY:qnav_gnn,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(qnav_cli PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(qnav_cli qnav_siamese qnav_gnn)
install(TARGETS qnav_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

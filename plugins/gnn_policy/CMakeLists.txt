# The paper's learned action-node policy ("Action Node Selection Policy", Eq. 6-9).
# libqnav_gnn: the graph the policy reads (policy_graph), the privileged expert, rollouts and
# the DAgger + PPO trainer behind `qnav train` (plain C++), and the network with its
# checkpoint and training steps (policy_net.cpp, the one torch translation unit). A shared
# library (not a plugin), so the CLI's trainer, the benchmark and the tests call it directly.
add_library(qnav_gnn SHARED
  src/policy_graph.cpp
  src/expert.cpp
  src/rollout.cpp
  src/policy_trainer.cpp
  src/checkpoint_path.cpp
  src/policy_net.cpp)
target_include_directories(qnav_gnn PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(qnav_gnn SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_link_libraries(qnav_gnn PUBLIC qnav PRIVATE qnav_torch_archive ${TORCH_LIBRARIES} opencv_core opencv_imgproc opencv_imgcodecs
  qnav_warnings)
# The committed checkpoints: the source tree's folder, else the installed copy.
target_compile_definitions(qnav_gnn PRIVATE
  QNAV_GNN_SOURCE_CHECKPOINTS="${PROJECT_SOURCE_DIR}/checkpoints/gnn_pointer"
  QNAV_GNN_INSTALLED_CHECKPOINTS="${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/qnav/checkpoints/gnn_pointer")
set_target_properties(qnav_gnn PROPERTIES INSTALL_RPATH "$ORIGIN")
install(TARGETS qnav_gnn LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY "${PROJECT_SOURCE_DIR}/checkpoints/gnn_pointer" DESTINATION "${CMAKE_INSTALL_DATADIR}/qnav/checkpoints"
  OPTIONAL)

# selection_policy `gnn_pointer`.
qnav_add_plugin(NAME gnn_pointer SOURCES gnn_pointer.cpp LINK qnav_gnn)

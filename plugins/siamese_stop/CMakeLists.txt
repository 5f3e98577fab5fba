# The paper's learned stop ("a lightweight Siamese classifier following Modular ImageNav").
# libqnav_siamese: the features (stop_features), the labelled pair set and its metrics, the
# ground-truth pair samplers (around the goal, along flights) and the trainer behind `qnav train-stop` (plain C++), and the
# network with its checkpoint and training step (siamese_net.cpp, the one torch translation
# unit). A shared library (not a plugin), so the CLI's trainer and the tests call it directly.
add_library(qnav_siamese SHARED
  src/stop_features.cpp
  src/pair_set.cpp
  src/pair_sampler.cpp
  src/flight_sampler.cpp
  src/checkpoint_path.cpp
  src/stop_trainer.cpp
  src/siamese_net.cpp)
target_include_directories(qnav_siamese PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(qnav_siamese SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_link_libraries(qnav_siamese PUBLIC qnav PRIVATE qnav_torch_archive ${TORCH_LIBRARIES} opencv_core opencv_imgproc opencv_imgcodecs
  qnav_warnings)
# The default checkpoint (colour-histogram + WordNet encoders of ours_greedy): the source
# tree's committed file, else the installed copy.
target_compile_definitions(qnav_siamese PRIVATE
  QNAV_SIAMESE_SOURCE_CHECKPOINT="${PROJECT_SOURCE_DIR}/checkpoints/siamese_stop/ours_greedy.pt"
  QNAV_SIAMESE_INSTALLED_CHECKPOINT="${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/qnav/checkpoints/siamese_stop/ours_greedy.pt")
set_target_properties(qnav_siamese PROPERTIES INSTALL_RPATH "$ORIGIN")
install(TARGETS qnav_siamese LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY "${PROJECT_SOURCE_DIR}/checkpoints/siamese_stop" DESTINATION "${CMAKE_INSTALL_DATADIR}/qnav/checkpoints"
  OPTIONAL)

# stop_criterion `siamese`.
qnav_add_plugin(NAME siamese_stop SOURCES siamese_stop.cpp LINK qnav_siamese)

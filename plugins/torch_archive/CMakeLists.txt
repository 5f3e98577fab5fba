# Header-only helpers shared by the learned plugins' LibTorch translation units.
add_library(qnav_torch_archive INTERFACE)
target_include_directories(qnav_torch_archive INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)

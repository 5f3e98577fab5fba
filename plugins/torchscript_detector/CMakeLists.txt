# detector `torchscript`: a user's TorchScript export of a detector (contract in
# torchscript_detector.cpp and docs/torchscript.md). torchscript_detector.cpp is the one torch
# translation unit; qnav_centernet lends its depth masks for models that output none.
qnav_add_plugin(NAME torchscript_detector SOURCES torchscript_detector.cpp
  LINK ${TORCH_LIBRARIES} qnav_centernet opencv_core opencv_imgproc)
target_include_directories(qnav_plugin_torchscript_detector SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})

# Warnings for qnav's own code; third-party headers come in as SYSTEM and stay quiet.
if(NOT TARGET qnav_warnings)
  add_library(qnav_warnings INTERFACE)
  target_compile_options(qnav_warnings INTERFACE
    $<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor>)
endif()

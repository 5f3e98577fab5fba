add_subdirectory(qnav)

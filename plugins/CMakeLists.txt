# One folder per plugin; each builds a MODULE library into the build's plugin folder.
add_subdirectory(simulator)
add_subdirectory(apartment)
add_subdirectory(scene_file)
add_subdirectory(oracle)
add_subdirectory(greedy_score)
add_subdirectory(orb_matcher)
add_subdirectory(feature_match_stop)

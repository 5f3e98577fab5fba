# One folder per plugin; each builds a MODULE library into the build's plugin folder.
add_subdirectory(simulator)
add_subdirectory(orb_matcher)
add_subdirectory(feature_match_stop)

# Exploration runs (`qnav explore`): fly from the first test episode's start of each scene
# with no goal and no stop criterion, until explore.max_path_length metres are flown, and
# record the explored fraction of the scene's free space against the distance flown.
defaults: [../benchmark.yaml]
pipeline:
  occupancy_map: {type: voxel_grid, resolution: '${map.resolution}', max_range: '${map.max_range}'}
  stop_criterion: null
  trajectory_planner: {type: astar_follower, horizon: 3.0}

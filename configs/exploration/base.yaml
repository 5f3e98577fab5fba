# Exploration runs (`qnav explore`): fly from the first test episode's start of each scene
# with no goal and no stop criterion, until explore.max_path_length metres are flown, and
# record the explored fraction of the scene's free space against the distance flown.
# Two choices of this benchmark (docs/exploration.md, "The initial scan, shorter flights between
# decisions"): a 360-degree turn in place before the first decision, and flights of at most
# 1.5 m between decisions (3 m in the navigation configs). Both add per metre to every selection
# rule; the scan costs the navigation methods episodes, so only these configs use it.
defaults: [../benchmark.yaml]
task:
  initial_scan_deg: 360
pipeline:
  occupancy_map: {type: voxel_grid, resolution: '${map.resolution}', max_range: '${map.max_range}'}
  stop_criterion: null
  trajectory_planner: {type: astar_follower, horizon: 1.5}

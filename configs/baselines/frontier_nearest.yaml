# A first real (non-oracle) baseline: OctoMap occupancy at 0.1 m from depth, the nearest
# frontier as the next goal, A* on the known map with a simple path follower, and a stop
# criterion from ORB matching between the goal image and the current view. Later issues grow
# these parts into the paper's stages (viewpoint generation, memory graph, policy, B-spline).
defaults: [../benchmark.yaml]
pipeline:
  occupancy_map:
    type: octomap
    resolution: ${map.resolution}
    max_range: ${map.max_range}
  node_generators:
    frontier: {type: nearest_frontier}
  selection_policy: {type: greedy_score}
  # Plans only through known free space and replans every 3 m with fresh observations.
  trajectory_planner: {type: astar_follower, horizon: 3.0}
  stop_criterion:
    type: feature_match
    matcher: ${pipeline.feature_matcher}
    min_count: 20
    max_depth: 1.5     # the success radius: stop once the recognised goal is that near

# A first real (non-oracle) baseline: OctoMap occupancy at 0.1 m from depth, the nearest
# frontier as the next goal (and a node in front of the goal once ORB recognises it), A* on
# the known map with a simple path follower, and a stop criterion from ORB matching between
# the goal image and the current view. Later issues grow
# these parts into the paper's stages (viewpoint generation, memory graph, policy, B-spline).
defaults: [../benchmark.yaml]
pipeline:
  occupancy_map:
    type: octomap
    resolution: ${map.resolution}
    max_range: ${map.max_range}
  node_generators:
    frontier: {type: nearest_frontier, min_cluster_size: 30, min_distance: 1.0}
    # Once ORB matching sees the goal, a node 1 m in front of the matched surface (greedy_score
    # prefers it to any frontier). Remove it with pipeline.node_generators.approach=null.
    approach: {type: match_approach, matcher: '${templates.matcher}', min_count: 20}
  selection_policy: {type: greedy_score}
  # Plans only through known free space and replans every 3 m with fresh observations.
  trajectory_planner: {type: astar_follower, horizon: 3.0}
  stop_criterion:
    type: feature_match
    matcher: ${templates.matcher}
    min_count: 20
    max_depth: 1.5     # the success radius: stop once the recognised goal is that near

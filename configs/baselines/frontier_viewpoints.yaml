# The paper's exploration action nodes with a heuristic policy: frontier_viewpoints (Eq. 3:
# viewpoints around PCL frontier clusters scored by IG, yaw change and safe A* length), the
# highest score chosen (greedy_score stands in for the learned policy until it exists), and
# otherwise the frontier_nearest baseline's parts (ORB approach node and stop).
defaults: [frontier_nearest.yaml]
pipeline:
  node_generators:
    frontier: {type: frontier_viewpoints}

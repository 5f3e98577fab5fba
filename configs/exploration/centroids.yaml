# Exploration without viewpoint generation: frontier cluster centroids as nodes, the nearest
# (by safe A* length) chosen. The "w/o viewpoint generation" reference of the exploration benchmark.
defaults: [base.yaml]
pipeline:
  node_generators:
    frontier: {type: frontier_centroids}
  selection_policy: {type: nearest}

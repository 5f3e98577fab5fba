# Exploration with the paper's viewpoint generation (Eq. 3) and FUEL's hierarchical planning
# choosing among the nodes: a global tour through the frontier clusters (open ATSP on flight
# times), refined locally over the next clusters' viewpoints.
defaults: [base.yaml]
pipeline:
  node_generators:
    frontier: {type: frontier_viewpoints}
  selection_policy: {type: fuel_tour}

# Exploration with the paper's viewpoint generation (Eq. 3) and the highest score chosen.
defaults: [base.yaml]
pipeline:
  node_generators:
    frontier: {type: frontier_viewpoints}
  selection_policy: {type: greedy_score}

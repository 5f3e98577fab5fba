# The selection-policy comparison with FUEL's hierarchical planning choosing among the same
# nodes: a global tour through the frontier clusters (open ATSP on flight times), refined over
# the next clusters' viewpoints. ORACLE stop, as greedy_score.yaml.
defaults: [greedy_score.yaml]
pipeline:
  selection_policy: {type: fuel_tour}

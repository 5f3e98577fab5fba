# The oracle agent: flies the true shortest path and stops at the success pose. It reads
# simulator ground truth, so every stage that does says `oracle: true`. On the test split it
# must reach SR >= 0.98 and SPL >= 0.95: the end-to-end check of the benchmark's metrics.
defaults: [../benchmark.yaml]
pipeline:
  node_generators:
    oracle: {type: oracle_goal, oracle: true}
  selection_policy: {type: greedy_score}
  trajectory_planner: {type: oracle_path, oracle: true}
  stop_criterion: {type: oracle_success, oracle: true}

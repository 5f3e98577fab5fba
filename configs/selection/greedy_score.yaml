# The selection-policy comparison (issue: exploration that commits; docs/exploration.md):
# the paper's viewpoint generation (Eq. 3) with the highest score chosen, and the ORACLE stop
# (oracle_success reads ground truth: it stops once the goal is within the success distance and
# in view), so that recognition is taken out and SR / SPL measure how well the exploration
# brings the drone to the goal's view. No match_approach node: nothing but exploration moves it.
defaults: [../baselines/frontier_viewpoints.yaml]
pipeline:
  node_generators:
    approach: null
  stop_criterion: {type: oracle_success, oracle: true}

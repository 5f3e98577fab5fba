# The selection-policy comparison (issue: exploration that commits; docs/exploration.md):
# the paper's viewpoint generation (Eq. 3) with the highest score chosen, and the ORACLE stop
# (oracle_success reads ground truth: it stops once the goal is within the success distance and
# in view), so that recognition is taken out and SR / SPL measure how well the exploration
# brings the drone to the goal's view. The baseline's match_approach node stays (ORB matches
# of the goal image give a node 1 m before the matched surface), as in the measurement the
# exploration issue starts from; pipeline.node_generators.approach=null leaves only exploration.
defaults: [../baselines/frontier_viewpoints.yaml]
pipeline:
  stop_criterion: {type: oracle_success, oracle: true}

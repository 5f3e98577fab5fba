# The trajectory-planner comparison (issue: trajectory generation; docs/trajectory_planning.md):
# the same node generator (frontier_viewpoints, Eq. 3) and policy (greedy_score) with the
# planner `astar_follower`, and the ORACLE stop (oracle_success reads ground truth: it stops once the goal
# is within the success distance and in view), so that recognition is taken out and SR, SPL and
# CFR measure how well the planner brings the drone to the goal's view without collisions.
defaults: [../baselines/frontier_viewpoints.yaml]
# One budget for the three planners: 240 s of flight. Their decisions cover different flight
# times (astar_follower a whole plan, bspline its 1.5 s commit, direct_velocity one 0.5 s
# command), so a decision count would give them different amounts of flying.
task:
  step_limit: 5000
  max_flight_time: 240
pipeline:
  # The same policy for the three planners: greedy_score keeping its last choice until it is
  # reached or clearly beaten (commit; docs/trajectory_planning.md, "Re-measured, stop 25").
  selection_policy: {type: greedy_score, commit: true}
  trajectory_planner: {type: astar_follower, horizon: 3.0}
  stop_criterion: {type: oracle_success, oracle: true}

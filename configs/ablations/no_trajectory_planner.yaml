# Table II "w/o Trajectory Planner": the full method with the selected node turned straight into a
# velocity + yaw-rate command held for one control period (0.5 s): no search, no optimisation.
# A decision now covers 0.5 s of flight instead of a whole plan, so the decision budget is
# raised to keep the flight-time budget comparable (150 decisions of the planner's configs fly
# about as long as 750 commands; see docs/trajectory_planning.md for the measured flight times).
defaults: [../methods/ours.yaml]
task:
  step_limit: 750
pipeline:
  trajectory_planner: {type: direct_velocity, control_period: 0.5}

# The paper's full method ("Ours"): the memory graph, exploration and shortcut viewpoints
# and the goal-object stop of ours_greedy, with the learned policy
# (graph encoder Eq. 6-9 + pointer network) in the selection slot. Its checkpoint was trained
# with `qnav train configs/methods/ours.yaml` (docs/learned_policy.md). The detector is the
# simulated open-vocabulary one: an ORACLE (it reads the simulator's instance masks).
defaults: [ours_greedy.yaml]
# The checkpoints were trained with astar_follower's decisions (a node flown to its end, 150 of
# them; the policy reads step / task.step_limit), so this file and the ablations on it keep them
# until the policy is retrained on bspline's (docs/learned_policy.md).
task:
  step_limit: 150
  max_flight_time: 0
pipeline:
  trajectory_planner: {type: astar_follower, horizon: 3.0}
  # The checkpoints (ours.pt and the ablations' that build on this file) were trained on the
  # earlier inspection rings (circles about the box centre); a policy is evaluated on the
  # action nodes it was trained on until it is retrained (docs/learned_policy.md).
  node_generators:
    shortcut: {type: object_viewpoints, rings: centre, radius_max: 1.6}
  selection_policy: {type: gnn_pointer, checkpoint: ours.pt}

# The paper's full method ("Ours"): the memory graph, exploration and shortcut viewpoints
# and the goal-object stop of ours_greedy, with the learned policy
# (graph encoder Eq. 6-9 + pointer network) in the selection slot. Its checkpoint was trained
# with `qnav train configs/methods/ours.yaml` (docs/learned_policy.md). The detector is the
# simulated open-vocabulary one: an ORACLE (it reads the simulator's instance masks).
defaults: [ours_greedy.yaml]
# Flight: bspline with ours_greedy's budgets (400 s of flight), so the two rows differ only in
# the selection policy. The checkpoints were trained with astar_follower's decisions (150 of
# them, a node flown to its end or 3 m); flying bspline, whose re-plans are decisions too, it
# reached 0.47 SR on the test split against 0.33 with astar_follower (docs/learned_policy.md,
# "Flying bspline"). The step feature reads step / task.step_limit, so it stays near 0 here.
pipeline:
  # The checkpoints (ours.pt and the ablations' that build on this file) were trained on the
  # earlier inspection rings (circles about the box centre); a policy is evaluated on the
  # action nodes it was trained on until it is retrained (docs/learned_policy.md).
  node_generators:
    shortcut: {type: object_viewpoints, rings: centre, radius_max: 1.6}
  selection_policy: {type: gnn_pointer, checkpoint: ours.pt}

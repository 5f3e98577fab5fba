# The paper's full method ("Ours"): the memory graph, exploration and shortcut viewpoints
# and the goal-object stop of ours_greedy, with the learned policy
# (graph encoder Eq. 6-9 + pointer network) in the selection slot. The detector is the
# simulated open-vocabulary one: an ORACLE (it reads the simulator's instance masks).
defaults: [ours_greedy.yaml]
# Flight, action nodes and budgets are ours_greedy's (bspline, the footprint inspection rings,
# 400 s of flight), so the two rows differ only in the selection policy. ours.pt was trained on
# these decisions (docs/learned_policy.md, "The observable expert"):
#   qnav train configs/methods/ours.yaml dataset.episodes_per_difficulty=40 --temperature 0.25 \
#     --validation-step-limit 150 --expert observable
# (the ablations that build on this file use it too; no_obj_obs_fusion has its own).
pipeline:
  selection_policy: {type: gnn_pointer, checkpoint: ours.pt}

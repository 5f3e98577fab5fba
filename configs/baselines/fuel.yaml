# The paper's FUEL baseline: frontier exploration that ignores the goal image while choosing
# where to fly (Eq. 3 viewpoints, FUEL's hierarchical planning: the global tour through the
# frontier clusters and the local refinement, `fuel_tour`),
# with a goal-image detection module added so it can finish (the paper: "we add a goal-image
# detection module so that the agent can terminate the exploration once the target instance
# becomes visible"). The module is the same perception as ours_greedy (the simulated
# open-vocabulary detector, an ORACLE, and its encoders): an object it recognises as the goal
# is approached through inspection viewpoints and the goal_object stop ends the episode. No
# feature matcher and a selection rule that never reads the memory.
defaults: [../methods/ours_greedy.yaml]
shortcut:
  trigger: recognition
pipeline:
  feature_matcher: null
  selection_policy: {type: fuel_tour}

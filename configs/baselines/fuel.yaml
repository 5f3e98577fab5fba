# The paper's FUEL baseline: frontier exploration that ignores the goal image while choosing
# where to fly (Eq. 3 viewpoints, the highest score: FUEL's global tour is a separate policy),
# with a goal-image detection module added so it can stop (the paper: "we add a goal-image
# detection module so that the agent can terminate the exploration once the target instance
# becomes visible"). The detection module is the same perception as ours_greedy (the simulated
# open-vocabulary detector, an ORACLE, and its encoders) feeding the goal_object stop; no
# shortcut nodes, no feature matcher, and a selection rule that never reads the memory.
defaults: [../methods/ours_greedy.yaml]
pipeline:
  feature_matcher: null
  node_generators:
    shortcut: null
  selection_policy: {type: greedy_score}

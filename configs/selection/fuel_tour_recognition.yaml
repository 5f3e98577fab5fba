# Exploration with recognition made perfect: fuel_tour with the exploration benchmark's options
# (the turn in place in the tour, min_gain_ratio 0.7) and, in place of the baseline's
# match_approach node, `oracle_recognition`: once the goal instance has been in view at a
# decision, its nearest success pose is a shortcut node at every later decision. The paper's
# FUEL baseline with a goal-image detection module that never errs: what the exploration leaves
# to recognition. ORACLE twice (the recognition and the stop read ground truth).
defaults: [fuel_tour.yaml]
pipeline:
  node_generators:
    approach: null
    recognition: {type: oracle_recognition, oracle: true}
  selection_policy: {type: fuel_tour, tour_turn_in_place: true, min_gain_ratio: 0.7}

# Exploration with the paper's viewpoint generation (Eq. 3) and FUEL's hierarchical planning
# choosing among the nodes: a global tour through the frontier clusters (open ATSP on flight
# times), refined locally over the next clusters' viewpoints. Two departures from FUEL's rules,
# chosen on this benchmark (docs/exploration.md, "The turn in place in the tour"): the turn in
# place is a stop of the tour, and only the clusters that see at least 70% of the best
# cluster's IG are toured (AUC 0.662 against 0.413 with FUEL's rules at stop 29's base; 0.754 with
# this base's initial scan and 1.5 m flights).
defaults: [base.yaml]
pipeline:
  node_generators:
    frontier: {type: frontier_viewpoints}
  selection_policy: {type: fuel_tour, tour_turn_in_place: true, min_gain_ratio: 0.7}

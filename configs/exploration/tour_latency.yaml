# Exploration with the global tour ordered by its latency instead of its length: the clusters'
# IG-weighted arrival times (fuel_tour's objective: latency), the quantity whose complement is
# the area under the explored-volume curve; otherwise as tour.yaml (the turn in place in the
# tour, min_gain_ratio 0.7). docs/exploration.md, "A tour that sees most soonest".
defaults: [tour.yaml]
pipeline:
  selection_policy: {type: fuel_tour, tour_turn_in_place: true, min_gain_ratio: 0.7, objective: latency}

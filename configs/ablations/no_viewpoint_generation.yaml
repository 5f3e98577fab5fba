# Table II "w/o Viewpoint Generation": the full method with frontier-cluster centroids as the
# exploration action nodes (no cylindrical sampling, no Eq. 3 scoring of viewing directions;
# each centroid looks from the drone towards its cluster). The learned policy is the full
# method's: its inputs (node kind, IG, D, |Δψ|, links) exist for centroid nodes too.
defaults: [../methods/ours.yaml]
pipeline:
  node_generators:
    frontier: {type: frontier_centroids}

# ORACLE. discounted.yaml's nodes and utility with each exploration node's IG replaced by the
# true one (oracle_gain: the voxels unknown to the map that the rendered depth at the viewpoint
# would reveal). Not a method: the reference for how much a perfect IG estimate would add to the
# same candidates and the same greedy rule (docs/exploration.md, "What a perfect IG would add").
defaults: [discounted.yaml]
pipeline:
  selection_policy: {type: oracle_gain, oracle: true}

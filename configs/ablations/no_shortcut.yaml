# Table II "w/o Shortcut Nodes": the full method without the object-inspection nodes (Eq. 4) and
# without the matcher that triggers them; the agent relies on exploration nodes alone and
# stops when an exploration flight happens to end near the goal.
defaults: [../methods/ours.yaml]
pipeline:
  feature_matcher: null
  node_generators:
    shortcut: null

# Table II "w/o Shortcut Nodes": ours_greedy without the object-inspection nodes that feature
# matching triggers (Eq. 4); the agent relies on exploration nodes alone.
defaults: [../methods/ours_greedy.yaml]
pipeline:
  feature_matcher: null
  node_generators:
    shortcut: null

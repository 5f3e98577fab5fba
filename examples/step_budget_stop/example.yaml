# Uses the out-of-tree plugin by type alone. base.yaml is found on the config search path.
defaults: [base.yaml]
pipeline:
  stop_criterion:
    type: step_budget
    max_decisions: 40
    patience: 3

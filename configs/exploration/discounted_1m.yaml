# discounted.yaml with flights of at most 1 m between decisions, a steeper discount
# (lambda_discount 0.15) and a smaller yaw term (lambda_yaw 0.1): the benchmark's best per metre
# so far (AUC 0.765 [0.696, 0.832] over 3 starts per test scene; docs/exploration.md, "A tour
# that sees most soonest, and the benchmark from three starts").
defaults: [discounted.yaml]
viewpoints:
  lambda_discount: 0.15
  lambda_yaw: 0.1
pipeline:
  trajectory_planner:
    horizon: 1.0

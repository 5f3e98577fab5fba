# Exploration with the paper's viewpoint generation and the highest score chosen, scored by the
# discounted utility (lambda_ig*IG*exp(-lambda_discount*D) + lambda_yaw*|dpsi|) instead of Eq. 3's
# sum: the benchmark's best per metre (docs/exploration.md, "The exploration utility").
defaults: [viewpoints.yaml]
viewpoints:
  utility: discounted
  lambda_discount: 0.1

# Table II "w/o Obj-to-Obs Feature Fusion": the full method with the encoder's cross-layer
# passing (Eq. 7) off, so the object layer never reaches the observation nodes or, through
# Eq. 9, the action nodes. The policy was retrained that way
# by ours.pt's recipe (`qnav train configs/ablations/no_obj_obs_fusion.yaml
# dataset.episodes_per_difficulty=40 --temperature 0.25 --validation-step-limit 150
# --expert observable`, docs/learned_policy.md).
defaults: [../methods/ours.yaml]
policy:
  cross_layer: false
pipeline:
  selection_policy: {checkpoint: no_obj_obs_fusion.pt}

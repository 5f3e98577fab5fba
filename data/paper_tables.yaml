# The paper's published results, read by `qnav table` (docs/tables.md) to print them beside ours.
#
# Source: "Flying to Image-Specified Objects: 3D Quadrotor Navigation via Cross-Graph Memory and
# Viewpoint Planning", Table I ("Comparative study results.") and Table II ("Ablation study
# results."), transcribed digit for digit. The paper reports SR, SPL and CFR per difficulty
# (Easy 1.5-4.5 m, Medium 4.5-7 m, Hard > 7 m) on Matterport3D scenes in the VisFly simulator,
# and no overall figures; ours come from this repository's simulator, so the two are the same
# metrics on different episodes.
#
# `configs:` names the configs of this repository that implement a row, as paths from the
# repository root; `qnav table` matches a config whose path ends with one of them. A config
# belongs to at most one row. Rows without `configs:` have no counterpart here (yet).
paper: "Flying to Image-Specified Objects: 3D Quadrotor Navigation via Cross-Graph Memory and Viewpoint Planning"
setting: "Matterport3D scenes in the VisFly simulator: the same metrics on other episodes; no overall figures"
tables:
  - table: Table I
    caption: Comparative study results.
    rows:
      - method: OVRL-v2-IIN
        easy: {SR: 0.47, SPL: 0.23, CFR: 0.67}
        medium: {SR: 0.24, SPL: 0.11, CFR: 0.55}
        hard: {SR: 0.09, SPL: 0.03, CFR: 0.83}
      - method: FUEL
        configs: [configs/baselines/fuel.yaml]
        easy: {SR: 0.85, SPL: 0.43, CFR: 0.20}
        medium: {SR: 0.53, SPL: 0.16, CFR: 0.28}
        hard: {SR: 0.39, SPL: 0.05, CFR: 0.44}
      - method: MOD-IIN
        easy: {SR: 0.71, SPL: 0.33, CFR: 0.27}
        medium: {SR: 0.59, SPL: 0.21, CFR: 0.35}
        hard: {SR: 0.21, SPL: 0.09, CFR: 0.39}
      - method: Modular ImageNav
        easy: {SR: 0.73, SPL: 0.48, CFR: 0.26}
        medium: {SR: 0.42, SPL: 0.33, CFR: 0.31}
        hard: {SR: 0.40, SPL: 0.18, CFR: 0.38}
      - method: IEVE
        easy: {SR: 0.85, SPL: 0.53, CFR: 0.36}
        medium: {SR: 0.51, SPL: 0.29, CFR: 0.46}
        hard: {SR: 0.44, SPL: 0.21, CFR: 0.45}
      - method: Topo-Metric ImageNav
        easy: {SR: 0.89, SPL: 0.50, CFR: 0.30}
        medium: {SR: 0.57, SPL: 0.34, CFR: 0.46}
        hard: {SR: 0.46, SPL: 0.29, CFR: 0.43}
      - method: Ours (full)
        configs: [configs/methods/ours.yaml]
        easy: {SR: 0.88, SPL: 0.58, CFR: 0.21}
        medium: {SR: 0.69, SPL: 0.43, CFR: 0.37}
        hard: {SR: 0.55, SPL: 0.31, CFR: 0.40}
  - table: Table II
    caption: Ablation study results.
    rows:
      # The same numbers as Table I's "Ours (full)", whose row holds the config.
      - method: Ours (full)
        easy: {SR: 0.88, SPL: 0.58, CFR: 0.21}
        medium: {SR: 0.69, SPL: 0.43, CFR: 0.37}
        hard: {SR: 0.55, SPL: 0.31, CFR: 0.40}
      - method: w/o Obj-to-Obs Feature Fusion
        configs: [configs/ablations/no_obj_obs_fusion.yaml]
        easy: {SR: 0.54, SPL: 0.43, CFR: 0.18}
        medium: {SR: 0.57, SPL: 0.38, CFR: 0.29}
        hard: {SR: 0.31, SPL: 0.19, CFR: 0.35}
      - method: YOLOE → Mask R-CNN
        configs: [configs/ablations/closed_set_detector.yaml]
        easy: {SR: 0.59, SPL: 0.33, CFR: 0.15}
        medium: {SR: 0.46, SPL: 0.30, CFR: 0.23}
        hard: {SR: 0.24, SPL: 0.15, CFR: 0.35}
      - method: w/o Shortcut Nodes
        configs: [configs/ablations/no_shortcut.yaml]
        easy: {SR: 0.77, SPL: 0.46, CFR: 0.28}
        medium: {SR: 0.49, SPL: 0.27, CFR: 0.26}
        hard: {SR: 0.51, SPL: 0.23, CFR: 0.38}
      - method: w/o Viewpoint Generation
        configs: [configs/ablations/no_viewpoint_generation.yaml]
        easy: {SR: 0.52, SPL: 0.33, CFR: 0.35}
        medium: {SR: 0.39, SPL: 0.26, CFR: 0.49}
        hard: {SR: 0.22, SPL: 0.17, CFR: 0.67}
      - method: w/o Trajectory Planner
        configs: [configs/ablations/no_trajectory_planner.yaml]
        easy: {SR: 0.37, SPL: 0.15, CFR: 0.60}
        medium: {SR: 0.26, SPL: 0.18, CFR: 0.59}
        hard: {SR: 0.13, SPL: 0.08, CFR: 0.89}

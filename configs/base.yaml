# qnav base config: the paper's settings ("Simulation Setup", "Implementation Details").
# Methods, baselines and ablations compose this file through `defaults:` and state only what
# differs. Every key is documented in docs/config_reference.md (generated from the code).
seed: 0

camera:            # forward RGB-D camera: 256x256, 90°x90° FOV
  width: 256
  height: 256
  hfov_deg: 90.0
  vfov_deg: 90.0
  rate_hz: 10.0    # frames handed to the navigation loop along each flight
  min_depth: 0.1
  max_depth: 10.0
  depth_noise_std: 0.0

task:
  step_limit: 150          # decisions per episode
  success_distance: 1.5    # metres to the goal instance, with the instance in view

agent:
  body_radius: 0.2
  v_max: 2.0               # velocity limit for trajectory generation, m/s
  a_max: 2.0
  yaw_rate_max_deg: 90.0

map:
  resolution: 0.1          # occupancy grid resolution, metres
  max_range: 4.5

viewpoints:                # Eq. 3 / Eq. 4 and the cylindrical viewpoint sampling
  lambda_ig: 1.0
  lambda_cov: 1.0
  lambda_yaw: 0.3
  lambda_path: 0.1
  spacing: 0.5             # metres between viewpoints along each frontier cluster
  yaw_step_deg: 30.0

reward:                    # Eq. 2
  omega_d: 1.0
  omega_s: 0.01
  goal_reward: 10.0

policy:                    # graph encoder + pointer-network decoder
  hidden_size: 128
  layers: 2
  heads: 4
  decoder_layers: 2
  cross_layer: true        # Eq. 7: object-to-observation passing (false: the fusion ablation)

memory:                    # the memory graph's update rules (Eq. 1, 2); defaults documented in docs/perception.md
  observation_similarity: 0.9
  merge_distance: 0.5
  merge_similarity: 0.5

shortcut:                  # shortcut action nodes: matcher count between I_g and the view
  min_count: 20
  count: inliers

# Blocks kept only for ${...} interpolation: one matcher's settings shared by the stop, the
# approach generator and (in the memory methods) pipeline.feature_matcher.
templates:
  matcher:
    type: orb
    features: 1000
    ratio: 0.8
    geometry: fundamental

pipeline:
  stop_criterion:
    type: feature_match
    matcher: ${templates.matcher}
    min_count: 25
    count: inliers

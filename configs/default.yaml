# The main job's config (README command 1): the frontier baseline on the benchmark's test
# episodes (10 per difficulty). Swap the parent for another method or baseline, e.g.
# baselines/oracle.yaml.
defaults: [baselines/frontier_nearest.yaml]

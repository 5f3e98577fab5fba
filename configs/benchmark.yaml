# The benchmark: the paper's settings (base.yaml) in the furnished-apartment simulator, test
# split, Easy / Medium / Hard balanced. Methods and baselines compose this file.
defaults: [base.yaml]
dataset:
  split: test
  episodes_per_difficulty: 10
pipeline:
  environment:
    type: apartment
    train_scenes: 80
    test_scenes: 10

# ours_greedy with the paper's learned stop in place of the hand-set goal-object rule: "a
# lightweight Siamese classifier following Modular ImageNav; it issues a stop signal once the
# target is confidently detected" (stop_criterion `siamese`, trained by `qnav train-stop` on the
# train split; the default checkpoint is the committed one for these encoders).
defaults: [ours_greedy.yaml]
pipeline:
  stop_criterion: {type: siamese}

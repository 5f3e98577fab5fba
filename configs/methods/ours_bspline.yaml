# The full method ("Ours") with a policy trained on the decisions it flies: bspline re-plans
# (every 1.5 s of flight), the inspection rings about the object's footprint, and the expert's
# label at a softmax temperature of 0.25 m, the true-path expert labelling every decision (stop
# 22). ours.yaml's ours.pt has the same recipe with the observable expert (--expert observable);
# this config is its "before". Trained with (docs/learned_policy.md, "Trained on bspline"):
#   qnav train configs/methods/ours.yaml dataset.episodes_per_difficulty=40 --temperature 0.25 \
#     --validation-step-limit 150 pipeline.node_generators.shortcut.rings=footprint \
#     pipeline.node_generators.shortcut.radius_max=1.1
# The detector is the simulated open-vocabulary one: an ORACLE (it reads the instance masks).
defaults: [ours.yaml]
pipeline:
  node_generators:
    shortcut: {type: object_viewpoints, rings: footprint, radius_max: 1.1}
  selection_policy: {type: gnn_pointer, checkpoint: ours_bspline.pt}

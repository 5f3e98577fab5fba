# The paper's full pipeline with a hand-written selection rule in place of the learned policy:
# the memory graph (object and observation layers, Eq. 1-2) built from the simulated
# open-vocabulary detector (an ORACLE: it reads the simulator's instance masks, with a noise
# model), colour-histogram encoders for r^obs / r^obj, WordNet label embeddings for c^obj,
# exploration viewpoints (Eq. 3), shortcut viewpoints around the suspected goal object (Eq. 4)
# when ORB matching fires (the paper's trigger) or when the memory recognises a detection as
# the goal object (our addition: ORB rarely fires on these renders), memory_greedy selection
# (score + a bonus for nodes whose observation node sees objects like the goal) and the
# memory's goal-object stop. Flight: the bspline planner (FUEL's hybrid A* + B-spline, Eq. 5).
defaults: [../benchmark.yaml]
shortcut:
  trigger: either
# bspline re-plans every 1.5 s of flight and each re-plan is a decision, where the paper's 150
# steps are node selections each flown to its end (astar_follower's decisions). The budget is
# therefore flight time: 400 s, the longest flight of astar_follower's 150-decision episodes on
# the test split (docs/trajectory_planning.md, "The paper's configs fly bspline").
task:
  step_limit: 5000
  max_flight_time: 400
pipeline:
  occupancy_map:
    type: octomap
    resolution: ${map.resolution}
    max_range: ${map.max_range}
  detector: {type: simulated, oracle: true}
  observation_encoder: {type: color_histogram}
  object_encoder: {type: color_histogram}
  label_encoder: {type: wordnet}
  feature_matcher: ${templates.matcher}
  node_generators:
    frontier: {type: frontier_viewpoints}
    shortcut: {type: object_viewpoints}
  selection_policy: {type: memory_greedy}
  trajectory_planner: {type: bspline}
  # The last resort (docs/perception.md): with no action node left, fly to the most goal-like
  # object node, or without a goal object in I_g to the view most like I_g, and stop there.
  # Chosen on the first 30 train episodes (0.70 -> 0.73); fuel and ours inherit it.
  stop_criterion: {type: goal_object, last_resort: true, last_resort_view: true}

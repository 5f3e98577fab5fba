#include "qnav/navigation/navigator.hpp"

#include "qnav/error.hpp"

namespace qnav {

namespace {
void require(bool ok, const char* slot) {
  if (!ok) throw ConfigError(std::string("pipeline.") + slot + ": the navigation loop needs this stage");
}
}  // namespace

NavigationObserver::~NavigationObserver() = default;

NavigationOutcome navigate(Pipeline& p, const Episode& episode, const ImageRGB& goal_image,
                           const NavigatorOptions& options, NavigationObserver* observer) {
  require(p.environment != nullptr, "environment");
  require(!p.node_generators.empty(), "node_generators");
  require(p.selection_policy != nullptr, "selection_policy");
  require(p.trajectory_planner != nullptr, "trajectory_planner");
  if (options.require_stop_criterion) require(p.stop_criterion != nullptr, "stop_criterion");
  const CameraModel camera = p.settings.camera.model();

  NavigationOutcome out;
  if (p.occupancy_map) p.occupancy_map->reset();
  for (auto& [name, gen] : p.node_generators) gen->reset();
  p.selection_policy->reset();
  p.trajectory_planner->reset();
  if (p.stop_criterion) p.stop_criterion->reset(goal_image);

  Observation obs = p.environment->reset(episode);
  auto integrate = [&](const Observation& o) {
    if (p.occupancy_map) p.occupancy_map->integrate(o.depth, o.pose, camera);
    out.trajectory.push_back(o.pose.position);
    ++out.frames;
    if (observer) observer->on_frame(o, p.occupancy_map.get(), out.path_length);
  };
  integrate(obs);
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  int planning_failures = 0;

  for (int step = 0; step < options.step_limit; ++step) {
    // Stop criterion(goal, observation) -> stop, or the next decision.
    const StopDecision stop = p.stop_criterion ? p.stop_criterion->decide(obs) : StopDecision{};
    if (stop.stop) {
      out.termination = Termination::stopped;
      out.reason = stop.reason;
      out.steps = step;
      out.final_observation = obs;
      return out;
    }
    // Node generators -> action nodes.
    NodeGenerationInput gin;
    gin.map = p.occupancy_map.get();
    gin.observation = &obs;
    gin.goal_image = &goal_image;
    gin.step = step;
    std::vector<ActionNode> nodes;
    for (auto& [name, gen] : p.node_generators) {
      auto more = gen->generate(gin);
      nodes.insert(nodes.end(), more.begin(), more.end());
    }
    if (nodes.empty()) {
      out.termination = Termination::no_action_nodes;
      out.reason = "no action nodes left";
      out.steps = step;
      out.final_observation = obs;
      return out;
    }
    // Policy -> one action node; planner -> trajectory. A node the planner cannot reach is
    // dropped and the policy chooses again among the rest (a few times per decision).
    const std::vector<ActionNode> generated = observer ? nodes : std::vector<ActionNode>{};
    std::vector<int> origin(nodes.size());  // index in `generated` of each node still offered
    for (int i = 0; i < static_cast<int>(origin.size()); ++i) origin[i] = i;
    int flown = -1;
    Trajectory traj;
    for (int attempt = 0; attempt < options.reselections && !nodes.empty(); ++attempt) {
      SelectionInput sin;
      sin.nodes = &nodes;
      sin.pose = obs.pose;
      sin.step = step;
      const int chosen = p.selection_policy->select(sin);
      if (chosen < 0 || chosen >= static_cast<int>(nodes.size())) break;
      PlannerInput pin;
      pin.start = obs.pose;
      pin.start_velocity = velocity;
      pin.goal = nodes[chosen].viewpoint;
      pin.map = p.occupancy_map.get();
      traj = p.trajectory_planner->plan(pin);
      if (traj.samples.size() >= 2) {
        flown = origin[chosen];
        break;
      }
      nodes.erase(nodes.begin() + chosen);
      origin.erase(origin.begin() + chosen);
    }
    if (observer) observer->on_decision(step, obs, p.occupancy_map.get(), generated, flown);
    if (traj.samples.size() < 2) {
      if (++planning_failures >= options.max_planning_failures) {
        out.termination = Termination::planning_failed;
        out.reason = "no trajectory for " + std::to_string(planning_failures) + " decisions in a row";
        out.steps = step + 1;
        out.final_observation = obs;
        return out;
      }
      continue;
    }
    planning_failures = 0;
    // Environment executes; each frame along the way is integrated.
    const ExecutionResult res = p.environment->execute(traj);
    const double before = out.path_length;
    for (size_t i = 0; i < res.frames.size(); ++i) {
      // Distance along the flight at each frame, for observers' curves.
      out.path_length = before + res.path_length * static_cast<double>(i + 1) / static_cast<double>(res.frames.size());
      integrate(res.frames[i]);
    }
    out.path_length = before + res.path_length;
    velocity = res.velocity;
    if (!res.frames.empty()) obs = res.frames.back();
    if (res.collided) {
      out.termination = Termination::collision;
      out.reason = "collision";
      out.steps = step + 1;
      out.final_observation = obs;
      return out;
    }
    if (options.max_path_length > 0 && out.path_length >= options.max_path_length) {
      out.termination = Termination::step_limit;
      out.reason = "distance budget reached";
      out.steps = step + 1;
      out.final_observation = obs;
      return out;
    }
  }
  // The last decision's flight may have ended with the goal in view.
  const StopDecision last = p.stop_criterion ? p.stop_criterion->decide(obs) : StopDecision{};
  out.termination = last.stop ? Termination::stopped : Termination::step_limit;
  out.reason = last.stop ? last.reason : "step limit reached";
  out.steps = options.step_limit;
  out.final_observation = obs;
  return out;
}

}  // namespace qnav

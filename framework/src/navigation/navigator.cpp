#include "qnav/navigation/navigator.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "qnav/error.hpp"
#include "qnav/memory/perception.hpp"
#include "qnav/planning/time_parametrization.hpp"

namespace qnav {

namespace {
void require(bool ok, const char* slot) {
  if (!ok) throw ConfigError(std::string("pipeline.") + slot + ": the navigation loop needs this stage");
}
}  // namespace

std::uint64_t episode_seed(std::uint64_t seed, const std::string& id) {
  std::uint64_t h = 1469598103934665603ull ^ (seed * 0x9E3779B97F4A7C15ull);
  for (unsigned char c : id) h = (h ^ c) * 1099511628211ull;
  return h;
}

NavigationObserver::~NavigationObserver() = default;

namespace {
// How near an inspection viewpoint a flight must end to have reached it, m.
constexpr double kViewpointReached = 0.3;

// Adds one execution to the episode's flight record.
void record_flight(FlightRecord& f, const Trajectory& traj, const ExecutionResult& res) {
  const double t0 = traj.samples.front().t;
  const double flown = res.interrupted ? res.duration : traj.commit_time;
  for (const TrajectorySample& s : traj.samples) {
    if (flown > 0 && s.t - t0 > flown + 1e-9) break;  // never flown
    f.max_reference_speed = std::max(f.max_reference_speed, s.velocity.norm());
    f.max_reference_acceleration = std::max(f.max_reference_acceleration, s.acceleration.norm());
  }
  f.max_speed = std::max(f.max_speed, res.max_speed);
  f.max_acceleration = std::max(f.max_acceleration, res.max_acceleration);
  for (TelemetrySample t : res.telemetry) {
    t.t += f.flight_time;
    f.telemetry.push_back(t);
  }
  f.flight_time += res.duration;
  f.interruptions += res.interrupted ? 1 : 0;
}
}  // namespace

NavigationOutcome navigate(Pipeline& p, const Episode& episode, const ImageRGB& goal_image,
                           const NavigatorOptions& options, NavigationObserver* observer) {
  require(p.environment != nullptr, "environment");
  require(!p.node_generators.empty(), "node_generators");
  require(p.selection_policy != nullptr, "selection_policy");
  require(p.trajectory_planner != nullptr, "trajectory_planner");
  if (options.require_stop_criterion) require(p.stop_criterion != nullptr, "stop_criterion");
  const CameraModel camera = p.settings.camera.model();

  NavigationOutcome out;
  MemoryGraph memory(p.settings.memory);
  Perception perception(p, memory);
  const bool has_memory = perception.active();
  if (p.occupancy_map) p.occupancy_map->reset();
  for (auto& [name, gen] : p.node_generators) gen->reset();
  p.selection_policy->reset();
  p.trajectory_planner->reset();
  if (p.stop_criterion) p.stop_criterion->reset(goal_image);

  Observation obs = p.environment->reset(episode);
  // Colour is read at decisions (the last frame of each flight) and, with a memory graph, on
  // every memory.frame_stride-th frame of a flight: the other frames need depth only.
  const int stride = p.settings.memory.frame_stride;
  p.environment->set_rgb_stride(has_memory && stride > 0 ? stride : 0);
  // After the environment's reset: a simulated detector reads the new episode's goal image.
  perception.reset(goal_image, episode_seed(static_cast<std::uint64_t>(p.settings.seed), episode.episode_id));
  auto integrate = [&](const Observation& o) {
    if (p.occupancy_map) p.occupancy_map->integrate(o.depth, o.pose, camera);
    out.trajectory.push_back(o.pose.position);
    ++out.frames;
    if (observer) observer->on_frame(o, p.occupancy_map.get(), out.path_length);
  };
  // Every exit goes through here, so the outcome always carries the final state.
  auto finish = [&](Termination t, std::string reason, int steps) {
    out.termination = t;
    out.reason = std::move(reason);
    out.steps = steps;
    out.final_observation = obs;
    out.object_nodes = static_cast<int>(memory.objects().size());
    out.observation_nodes = static_cast<int>(memory.observations().size());
    return out;
  };
  auto decide_stop = [&](const FramePerception& frame, int step) {
    if (!p.stop_criterion) return StopDecision{};
    StopInput in;
    in.observation = &obs;
    in.memory = has_memory ? &memory : nullptr;
    in.perception = has_memory ? &frame : nullptr;
    in.step = step;
    return p.stop_criterion->decide(in);
  };
  integrate(obs);
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero(), acceleration = Eigen::Vector3d::Zero();
  double yaw_rate = 0.0;
  int planning_failures = 0;
  FramePerception frame;

  // The environment executes a reference; each frame is integrated as it is made, and (when
  // `replan`) the planner may take control back when the map puts a new obstacle on the rest of
  // the reference. Frames before the last are perceived on the memory's stride; the last one (and
  // a frame that takes control back, which becomes the next decision's o_t) at the next decision.
  auto fly = [&](const Trajectory& traj, int step, bool replan) {
    const double before = out.path_length;
    size_t handed = 0;
    auto on_stride = [&](const Observation& o, int index) {
      if (has_memory && stride > 0 && (index + 1) % stride == 0) perception.observe(o, step);
    };
    const ExecutionResult res = p.environment->execute(traj, [&](const FlightFrame& f) {
      out.path_length = before + f.path_length;  // distance along the flight, for observers' curves
      integrate(*f.observation);
      ++handed;
      const bool go_on =
          f.last || !replan || p.trajectory_planner->still_clear(traj, f.elapsed, p.occupancy_map.get());
      if (go_on && !f.last) on_stride(*f.observation, f.index);
      return go_on;
    });
    // An environment that returned frames without handing them on: they are integrated now.
    for (size_t i = handed; i < res.frames.size(); ++i) {
      out.path_length = before + res.path_length * static_cast<double>(i + 1) / static_cast<double>(res.frames.size());
      integrate(res.frames[i]);
      if (i + 1 < res.frames.size()) on_stride(res.frames[i], static_cast<int>(i));
    }
    out.path_length = before + res.path_length;
    record_flight(out.flight, traj, res);
    velocity = res.velocity;
    acceleration = res.acceleration;
    yaw_rate = res.yaw_rate;
    if (!res.frames.empty()) obs = res.frames.back();
    return res;
  };

  // The episode's flight-time and distance budgets: the reason one is spent, or null.
  auto budget_spent = [&]() -> const char* {
    if (options.max_flight_time > 0 && out.flight.flight_time >= options.max_flight_time)
      return "flight-time budget reached";
    if (options.max_path_length > 0 && out.path_length >= options.max_path_length) return "distance budget reached";
    return nullptr;
  };

  // task.initial_scan_deg: before the first decision the drone turns in place, looking around the
  // start room (at most 120 degrees a turn, so each interpolated yaw turns the intended way).
  // No node is chosen and no decision is spent; the turn costs flight time only.
  if (p.settings.task.initial_scan_deg > 0) {
    TimeParametrizationOptions turn;
    turn.yaw_rate_max = p.settings.agent.yaw_rate_max_deg * M_PI / 180.0;
    const double total = p.settings.task.initial_scan_deg * M_PI / 180.0;
    const int parts = static_cast<int>(std::ceil(total / (2.0 * M_PI / 3.0) - 1e-9));
    for (int k = 0; k < parts; ++k) {
      const Trajectory traj = time_parametrize({obs.pose.position}, obs.pose.yaw(), obs.pose.yaw() + total / parts, turn);
      if (traj.samples.size() < 2) break;
      const ExecutionResult res = fly(traj, 0, false);
      if (res.collided) return finish(Termination::collision, "collision", 0);
      if (const char* spent = budget_spent()) return finish(Termination::step_limit, spent, 0);
    }
  }

  // The last resort (StopCriterion::last_resort): once no action node is left, the object
  // node the stop would choose (the loop then offers only its inspection nodes and stops when a
  // flight has reached one) or a view (its pose is the one node, stopped at on arrival).
  LastResort last_resort;
  bool last_resort_reached = false;

  for (int step = 0; step < options.step_limit; ++step) {
    // Detector + encoders -> memory update; matcher -> shortcut suspects.
    frame = perception.observe(obs, step);
    perception.update_shortcuts(obs, frame);
    if (last_resort.object_node >= 0) perception.insist(last_resort.object_node);
    out.shortcut_triggers += frame.shortcut_triggered ? 1 : 0;
    if (observer && has_memory) observer->on_memory(step, memory);
    // Stop criterion(goal, observation, memory) -> stop, or the next decision.
    const StopDecision stop = decide_stop(frame, step);
    if (stop.stop) return finish(Termination::stopped, stop.reason, step);
    if (last_resort_reached) return finish(Termination::stopped, "last resort: " + last_resort.reason, step);
    // Node generators -> action nodes.
    NodeGenerationInput gin;
    gin.map = p.occupancy_map.get();
    gin.observation = &obs;
    gin.goal_image = &goal_image;
    gin.step = step;
    gin.objects = has_memory ? &perception.suspects() : nullptr;
    gin.memory = has_memory ? &memory : nullptr;
    std::vector<ActionNode> nodes;
    auto generate = [&] {
      nodes.clear();
      // A last resort at a view: its pose is the one node.
      if (last_resort.object_node < 0 && last_resort.observation_node >= 0) {
        const ObservationNode& v = memory.observations()[last_resort.observation_node];
        ActionNode n;
        n.viewpoint.position = v.position;
        n.viewpoint.yaw = v.yaw;
        n.observation_node = v.id;
        nodes.push_back(n);
        return;
      }
      for (auto& [name, gen] : p.node_generators) {
        auto more = gen->generate(gin);
        nodes.insert(nodes.end(), more.begin(), more.end());
      }
      // In the last resort only the chosen object's inspection nodes are offered.
      if (last_resort.object_node >= 0)
        nodes.erase(std::remove_if(nodes.begin(), nodes.end(),
                                   [&](const ActionNode& n) {
                                     return n.kind != ActionNode::Kind::shortcut || n.cluster != last_resort.object_node;
                                   }),
                    nodes.end());
    };
    generate();
    if (nodes.empty() && !last_resort.any() && has_memory && p.stop_criterion) {
      StopInput in;
      in.observation = &obs;
      in.memory = &memory;
      in.perception = &frame;
      in.step = step;
      last_resort = p.stop_criterion->last_resort(in);
      if (last_resort.object_node >= 0) perception.insist(last_resort.object_node);
      if (last_resort.object_node >= static_cast<int>(memory.objects().size()) ||
          last_resort.observation_node >= static_cast<int>(memory.observations().size()))
        throw Error("stop_criterion: last resort at object node " + std::to_string(last_resort.object_node) +
                    " / observation node " + std::to_string(last_resort.observation_node) +
                    ", which the memory graph does not have");
      if (last_resort.any()) generate();
    }
    if (nodes.empty())
      return finish(Termination::no_action_nodes,
                    last_resort.any() ? "no action nodes left (no inspection node for the last resort, " +
                                                       last_resort.reason + ")"
                                                 : "no action nodes left",
                    step);
    // Policy -> one action node; planner -> trajectory. A node the planner cannot reach is
    // dropped and the policy chooses again among the rest (a few times per decision).
    const std::vector<ActionNode> generated = observer ? nodes : std::vector<ActionNode>{};
    std::vector<int> origin(nodes.size());  // index in `generated` of each node still offered
    for (int i = 0; i < static_cast<int>(origin.size()); ++i) origin[i] = i;
    int flown = -1;
    ActionNode flown_node;
    Trajectory traj;
    for (int attempt = 0; attempt < options.reselections && !nodes.empty(); ++attempt) {
      SelectionInput sin;
      sin.nodes = &nodes;
      sin.pose = obs.pose;
      sin.step = step;
      sin.memory = gin.memory;
      sin.map = p.occupancy_map.get();
      sin.velocity = velocity;
      const int chosen = p.selection_policy->select(sin);
      if (chosen < 0 || chosen >= static_cast<int>(nodes.size())) break;
      PlannerInput pin;
      pin.start = obs.pose;
      pin.start_velocity = velocity;
      pin.start_acceleration = acceleration;
      pin.start_yaw_rate = yaw_rate;
      pin.goal = nodes[chosen].viewpoint;
      pin.map = p.occupancy_map.get();
      traj = p.trajectory_planner->plan(pin);
      if (traj.samples.size() >= 2) {
        flown = origin[chosen];
        flown_node = nodes[chosen];
        break;
      }
      nodes.erase(nodes.begin() + chosen);
      origin.erase(origin.begin() + chosen);
    }
    if (observer && flown >= 0) observer->on_tour(step, p.selection_policy->planned_tour());
    if (observer) observer->on_decision(step, obs, p.occupancy_map.get(), generated, flown);
    if (traj.samples.size() < 2) {
      if (++planning_failures >= options.max_planning_failures)
        return finish(Termination::planning_failed,
                      "no trajectory for " + std::to_string(planning_failures) + " decisions in a row", step + 1);
      continue;
    }
    planning_failures = 0;
    const ExecutionResult res = fly(traj, step, true);
    if (res.collided) return finish(Termination::collision, "collision", step + 1);
    // A suspect was inspected when an uninterrupted flight towards its inspection viewpoint
    // ended on the viewpoint or within task.success_distance of the object's box: the drone
    // was where the stop could fire. A planner that flies a prefix of the way per decision
    // (bspline: up to its commit time) gets there on a later leg; before stop 24 every leg
    // counted, and bspline dropped a suspect about 3 s into the approach. Then, if the stop does
    // not fire at the next decision, the suspect counts one inspection more (Perception drops it
    // after max_inspections).
    const bool on_viewpoint =
        !res.interrupted && (obs.pose.position - flown_node.viewpoint.position).norm() <= kViewpointReached;
    const bool reached =
        flown_node.kind == ActionNode::Kind::shortcut && !res.interrupted &&
        (on_viewpoint ||
         (flown_node.cluster >= 0 && flown_node.cluster < static_cast<int>(memory.objects().size()) &&
          memory.objects()[flown_node.cluster].box.exteriorDistance(obs.pose.position) <= p.settings.task.success_distance));
    if (reached) perception.inspected(flown_node.cluster);
    if (last_resort.object_node >= 0 ? reached && flown_node.cluster == last_resort.object_node
                                     : last_resort.observation_node >= 0 && on_viewpoint &&
                                           flown_node.observation_node == last_resort.observation_node)
      last_resort_reached = true;
    if (const char* spent = budget_spent()) return finish(Termination::step_limit, spent, step + 1);
  }
  // The last decision's flight may have ended with the goal in view.
  frame = perception.observe(obs, options.step_limit);
  const StopDecision last = decide_stop(frame, options.step_limit);
  return finish(last.stop ? Termination::stopped : Termination::step_limit, last.stop ? last.reason : "step limit reached",
                options.step_limit);
}

}  // namespace qnav

#include "qnav/gnn_policy/policy_graph.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_map>

#include "qnav/error.hpp"
#include "qnav/memory/memory_graph.hpp"

namespace qnav::gnn {

namespace {

constexpr double kPositionScale = 5.0;   // metres: relative positions and edge lengths
constexpr double kDistanceScale = 10.0;  // metres: D_i, edge weights, node distances
constexpr double kAgeScale = 50.0;       // decisions

// World vector -> the drone's yaw frame (x forward, y left, z up), scaled.
Eigen::Vector3d local(const Eigen::Vector3d& world, const Pose& pose) {
  const double c = std::cos(pose.yaw()), s = std::sin(pose.yaw());
  const Eigen::Vector3d d = world - pose.position;
  return Eigen::Vector3d(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z()) / kPositionScale;
}

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

float f(double v) { return std::isfinite(v) ? static_cast<float>(v) : 0.0f; }

}  // namespace

PolicyGraph build_policy_graph(const SelectionInput& in, const GraphOptions& options) {
  PolicyGraph g;
  const Pose& pose = in.pose;
  const MemoryGraph* memory = in.memory;
  const int step_limit = std::max(1, options.step_limit);

  // ---- observation layer: f^obs = (r^obs, g^obs, c^obs) read as [cos(r^obs, g^obs),
  // c^obs in the drone frame (3), its distance, age, is-current, objects seen / 10].
  // Rows by node id (the memory's ids are not promised to be indices).
  std::unordered_map<int, int> row_of_observation, row_of_object;
  auto observation_row = [&](int id) {
    const auto it = row_of_observation.find(id);
    return it == row_of_observation.end() ? -1 : it->second;
  };
  if (memory) {
    const auto& obs = memory->observations();
    for (const auto& n : obs) row_of_observation.emplace(n.id, g.observations++);
    for (const auto& n : memory->objects()) row_of_object.emplace(n.id, static_cast<int>(row_of_object.size()));
    std::vector<int> seen(obs.size(), 0);
    for (const auto& e : memory->object_edges())
      if (observation_row(e.observation) >= 0) ++seen[observation_row(e.observation)];
    for (size_t i = 0; i < obs.size(); ++i) {
      const ObservationNode& n = obs[i];
      const Eigen::Vector3d p = local(n.position, pose);
      const float row[kObservationFeatures] = {
          f(n.goal_similarity), f(p.x()), f(p.y()), f(p.z()),
          f((n.position - pose.position).norm() / kDistanceScale), f((in.step - n.step) / kAgeScale),
          n.id == memory->current_observation() ? 1.0f : 0.0f, f(seen[i] / 10.0)};
      g.observation_features.insert(g.observation_features.end(), row, row + kObservationFeatures);
    }
    for (const auto& [a, b] : memory->temporal_edges()) {
      const int ra = observation_row(a), rb = observation_row(b);
      if (ra < 0 || rb < 0) continue;
      const float d = f((obs[ra].position - obs[rb].position).norm() / kPositionScale);
      g.observation_edges.push_back({ra, rb, d});
      g.observation_edges.push_back({rb, ra, d});
    }

    // ---- object layer: f^obj = (r^obj_t, r^obj_g, c^obj_t, c^obj_g, b^obj_t) read as
    // [cos(r^obj, r^obj_g), cos(c^obj, c^obj_g), the memory's combined goal similarity,
    // has-label-embedding, detection score, log(1 + sightings) / 3, box centre in the drone
    // frame (3), its distance, b^obj (3, metres / 2), age, same label as the goal object].
    const GoalDescription& goal = memory->goal();
    for (const ObjectNode& n : memory->objects()) {
      ++g.objects;
      const bool semantic = memory->has_semantic(n);
      const Eigen::Vector3d c = local(n.box.center(), pose);
      const Eigen::Vector3d b = n.size() / 2.0;
      const bool same_label = goal.has_object && !goal.object.label.empty() && n.label == goal.object.label;
      const float row[kObjectFeatures] = {
          f(n.visual_similarity), semantic ? f(n.semantic_similarity) : 0.0f, f(memory->goal_similarity(n)),
          semantic ? 1.0f : 0.0f, f(n.confidence), f(std::log1p(std::max(0, n.sightings)) / 3.0),
          f(c.x()), f(c.y()), f(c.z()), f((n.box.center() - pose.position).norm() / kDistanceScale),
          f(b.x()), f(b.y()), f(b.z()), f((in.step - n.last_step) / kAgeScale), same_label ? 1.0f : 0.0f};
      g.object_features.insert(g.object_features.end(), row, row + kObjectFeatures);
    }
    for (const auto& e : memory->object_edges()) {
      const auto obj = row_of_object.find(e.object);
      const int o = observation_row(e.observation);
      if (obj == row_of_object.end() || o < 0) continue;
      g.object_edges.push_back({obj->second, o, f(e.distance / kPositionScale)});
    }
  }

  // ---- action nodes: [is-shortcut, IG over the decision's largest IG (exploration) or Cov
  // (shortcut), log(1 + IG) / 10, D_i, |Δψ| / π, the A* edge weight to the observation node,
  // S(V_i) ranked within its kind (0..1), the viewpoint in the drone frame (3), has an
  // observation node, is the best-scored node of its kind].
  const std::vector<ActionNode> empty;
  const std::vector<ActionNode>& nodes = in.nodes ? *in.nodes : empty;
  double max_ig = 0.0;
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (const ActionNode& n : nodes) {
    const int k = n.kind == ActionNode::Kind::shortcut;
    if (!k) max_ig = std::max(max_ig, n.information);
    lo[k] = std::min(lo[k], n.viewpoint.score);
    hi[k] = std::max(hi[k], n.viewpoint.score);
  }
  for (const ActionNode& n : nodes) {
    const int k = n.kind == ActionNode::Kind::shortcut;
    const double information = k ? n.information : (max_ig > 0 ? n.information / max_ig : 0.0);
    const double ig = k ? 0.0 : std::log1p(std::max(0.0, n.information)) / 10.0;
    const double D = n.path_length >= 0 ? n.path_length : (n.viewpoint.position - pose.position).norm();
    const double rank = hi[k] > lo[k] ? (n.viewpoint.score - lo[k]) / (hi[k] - lo[k]) : 1.0;
    const Eigen::Vector3d p = local(n.viewpoint.position, pose);
    const int link = memory ? observation_row(n.observation_node) : -1;
    const float row[kActionFeatures] = {
        static_cast<float>(k), f(information), f(ig), f(D / kDistanceScale),
        f(std::abs(wrap(n.viewpoint.yaw - pose.yaw())) / M_PI), link >= 0 ? f(n.edge_weight / kDistanceScale) : 0.0f,
        f(rank), f(p.x()), f(p.y()), f(p.z()), link >= 0 ? 1.0f : 0.0f, n.viewpoint.score >= hi[k] ? 1.0f : 0.0f};
    g.action_features.insert(g.action_features.end(), row, row + kActionFeatures);
    g.action_observation.push_back(link);
    ++g.actions;
  }
  // The score prior: memory_greedy's preference, 0 for its pick (see policy_graph.hpp). Its
  // semantic bonus reads every object edge per node, so it is computed only when asked for.
  const SemanticValues sv =
      options.score_prior ? semantic_values(nodes, memory, options.prior) : SemanticValues{};
  double best[2] = {-1e300, -1e300};
  for (size_t i = 0; i < sv.value.size(); ++i) {
    const int k = nodes[i].kind == ActionNode::Kind::shortcut;
    best[k] = std::max(best[k], sv.value[i]);
  }
  const bool shortcut_offered = best[1] > -1e300;
  for (size_t i = 0; i < sv.value.size(); ++i) {
    const int k = nodes[i].kind == ActionNode::Kind::shortcut;
    const double within = std::max(-2.0, (sv.value[i] - best[k]) / sv.spread);
    g.prior.push_back(f(within - (!k && shortcut_offered ? 1.0 : 0.0)));
  }

  // ---- x_t: [velocity in the drone frame (3, / 2 m/s), height / 3 m, step / step_limit,
  // offered nodes / 50].
  const Eigen::Vector3d v = local(pose.position + in.velocity * kPositionScale, pose) / 2.0;
  g.state = {f(v.x()), f(v.y()), f(v.z()), f(pose.position.z() / 3.0), f(double(in.step) / step_limit),
             f(g.actions / 50.0)};

  // ---- f_g: g^obs, then [goal object found in I_g, its score, its mask's share of I_g].
  if (memory) {
    const GoalDescription& goal = memory->goal();
    const int width = options.goal_embedding >= 0 ? options.goal_embedding : static_cast<int>(goal.visual.size());
    if (options.goal_embedding >= 0 && static_cast<int>(goal.visual.size()) != width)
      throw Error("gnn policy: the goal image's embedding g^obs has " + std::to_string(goal.visual.size()) +
                  " values but the network was trained on " + std::to_string(width) +
                  " (another observation encoder)");
    g.goal.assign(goal.visual.begin(), goal.visual.end());
    double area = 0.0;
    if (goal.has_object && goal.object.mask.width > 0 && goal.object.mask.height > 0) {
      int on = 0;
      for (auto m : goal.object.mask.data) on += m != 0;
      area = double(on) / (double(goal.object.mask.width) * goal.object.mask.height);
    }
    g.goal.push_back(goal.has_object ? 1.0f : 0.0f);
    g.goal.push_back(goal.has_object ? f(goal.object.score) : 0.0f);
    g.goal.push_back(f(area));
  } else {
    g.goal.assign(std::max(0, options.goal_embedding) + kGoalScalars, 0.0f);
  }
  return g;
}

// ---- binary round trip ----

namespace {

template <class T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void put_vector(std::string& out, const std::vector<T>& v) {
  put(out, static_cast<std::uint32_t>(v.size()));
  if (!v.empty()) out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}
template <class T>
T get(const std::string& in, size_t& at) {
  if (at + sizeof(T) > in.size()) throw Error("policy graph record is truncated");
  T v;
  std::memcpy(&v, in.data() + at, sizeof(T));
  at += sizeof(T);
  return v;
}
template <class T>
std::vector<T> get_vector(const std::string& in, size_t& at, size_t expected = SIZE_MAX) {
  const auto n = get<std::uint32_t>(in, at);
  if (expected != SIZE_MAX && n != expected) throw Error("policy graph record is corrupt (a vector of " +
                                                          std::to_string(n) + " where " + std::to_string(expected) +
                                                          " were expected)");
  if (at + size_t(n) * sizeof(T) > in.size()) throw Error("policy graph record is truncated");
  std::vector<T> v(n);
  if (n) std::memcpy(v.data(), in.data() + at, size_t(n) * sizeof(T));
  at += size_t(n) * sizeof(T);
  return v;
}
constexpr std::uint32_t kGraphMagicV1 = 0x71676e31;  // "qgn1": before the score prior
constexpr std::uint32_t kGraphMagic = 0x71676e32;    // "qgn2"

}  // namespace

void write_graph(std::string& out, const PolicyGraph& g) {
  put(out, kGraphMagic);
  put(out, static_cast<std::int32_t>(g.observations));
  put(out, static_cast<std::int32_t>(g.objects));
  put(out, static_cast<std::int32_t>(g.actions));
  put_vector(out, g.observation_features);
  put_vector(out, g.object_features);
  put_vector(out, g.action_features);
  put_vector(out, g.action_observation);
  put_vector(out, g.observation_edges);
  put_vector(out, g.object_edges);
  put_vector(out, g.state);
  put_vector(out, g.goal);
  put_vector(out, g.prior);
}

PolicyGraph read_graph(const std::string& in, size_t& at) {
  const auto magic = get<std::uint32_t>(in, at);
  if (magic != kGraphMagic && magic != kGraphMagicV1) throw Error("policy graph record is corrupt (bad magic)");
  PolicyGraph g;
  g.observations = get<std::int32_t>(in, at);
  g.objects = get<std::int32_t>(in, at);
  g.actions = get<std::int32_t>(in, at);
  if (g.observations < 0 || g.objects < 0 || g.actions < 0) throw Error("policy graph record is corrupt (counts)");
  g.observation_features = get_vector<float>(in, at, size_t(g.observations) * kObservationFeatures);
  g.object_features = get_vector<float>(in, at, size_t(g.objects) * kObjectFeatures);
  g.action_features = get_vector<float>(in, at, size_t(g.actions) * kActionFeatures);
  g.action_observation = get_vector<int>(in, at, size_t(g.actions));
  g.observation_edges = get_vector<GraphEdge>(in, at);
  g.object_edges = get_vector<GraphEdge>(in, at);
  g.state = get_vector<float>(in, at, kStateFeatures);
  g.goal = get_vector<float>(in, at);
  if (g.goal.size() < size_t(kGoalScalars)) throw Error("policy graph record is corrupt (goal)");
  // A record from before the score prior (a resumed run's store), or of a graph built without
  // one, reads as no preference.
  if (magic == kGraphMagic) g.prior = get_vector<float>(in, at);
  if (g.prior.empty()) g.prior.assign(g.actions, 0.0f);
  if (g.prior.size() != size_t(g.actions)) throw Error("policy graph record is corrupt (score prior)");
  for (int a : g.action_observation)
    if (a < -1 || a >= g.observations) throw Error("policy graph record is corrupt (action link)");
  for (const auto& e : g.observation_edges)
    if (e.from < 0 || e.to < 0 || e.from >= g.observations || e.to >= g.observations)
      throw Error("policy graph record is corrupt (observation edge)");
  for (const auto& e : g.object_edges)
    if (e.from < 0 || e.to < 0 || e.from >= g.objects || e.to >= g.observations)
      throw Error("policy graph record is corrupt (object edge)");
  return g;
}

}  // namespace qnav::gnn

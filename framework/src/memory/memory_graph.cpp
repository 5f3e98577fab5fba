// The environment memory graph: update rules of "Environment Memory Graph Update" (Eq. 1, 2).
#include "qnav/memory/memory_graph.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <ostream>

#include "qnav/error.hpp"

namespace qnav {

double cosine_similarity(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.empty() || b.empty()) return 0.0;
  if (a.size() != b.size())
    throw Error("cosine_similarity: feature lengths differ (" + std::to_string(a.size()) + " vs " +
                std::to_string(b.size()) + "): two different encoders' features were compared");
  double ab = 0, aa = 0, bb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ab += static_cast<double>(a[i]) * b[i];
    aa += static_cast<double>(a[i]) * a[i];
    bb += static_cast<double>(b[i]) * b[i];
  }
  if (aa <= 0 || bb <= 0) return 0.0;
  return ab / std::sqrt(aa * bb);
}

int context_strips_present(const std::vector<float>& context, int blocks) {
  if (context.empty() || blocks <= 0 || context.size() % blocks != 0) return 0;
  const size_t k = context.size() / blocks;
  int n = 0;
  for (int s = 0; s < blocks; ++s)
    n += std::any_of(context.begin() + s * k, context.begin() + (s + 1) * k, [](float v) { return v != 0.0f; });
  return n;
}

ContextMatch context_match(const std::vector<float>& a, const std::vector<float>& b, int blocks) {
  if (a.empty() || b.empty() || blocks <= 0) return {};
  if (a.size() != b.size() || a.size() % blocks != 0)
    throw Error("context_similarity: context feature lengths " + std::to_string(a.size()) + " and " +
                std::to_string(b.size()) + " are not " + std::to_string(blocks) + " equal strips each");
  const size_t k = a.size() / blocks;
  double sum = 0;
  int n = 0;
  for (int s = 0; s < blocks; ++s) {
    double ab = 0, aa = 0, bb = 0;
    for (size_t i = s * k; i < (s + 1) * k; ++i) {
      ab += static_cast<double>(a[i]) * b[i];
      aa += static_cast<double>(a[i]) * a[i];
      bb += static_cast<double>(b[i]) * b[i];
    }
    if (aa <= 0 || bb <= 0) continue;
    sum += ab / std::sqrt(aa * bb);
    ++n;
  }
  if (n == 0) return {};
  return {sum / n, n};
}

int MemoryGraph::context_strips_required() const {
  const int goal = context_strips_present(goal_.object_context, kContextStrips);
  return goal == 0 ? 0 : std::max(1, std::min(options_.context_min_strips, goal));
}

MemoryGraph::MemoryGraph(MemoryOptions options) : options_(options) {}

void MemoryGraph::reset() {
  goal_ = GoalDescription{};
  objects_.clear();
  observations_.clear();
  object_edges_.clear();
  temporal_edges_.clear();
  current_ = -1;
}

void MemoryGraph::set_goal(GoalDescription goal) {
  goal_ = std::move(goal);
  for (auto& o : observations_) o.goal_similarity = cosine_similarity(o.visual, goal_.visual);
  for (auto& n : objects_) {
    n.visual_similarity = cosine_similarity(n.visual, goal_.object_visual);
    n.best_visual_similarity = n.visual_similarity;
    n.best_context_similarity = -1.0;
    n.semantic_similarity = cosine_similarity(n.semantic, goal_.semantic);
  }
}

namespace {
// An encoder that cannot embed an input (a label WordNet does not know) returns zeros: no
// evidence either way, not a dissimilarity.
bool informative(const std::vector<float>& v) {
  return std::any_of(v.begin(), v.end(), [](float x) { return x != 0.0f; });
}
}  // namespace

bool MemoryGraph::has_semantic(const ObjectNode& n) const { return informative(n.semantic) && informative(goal_.semantic); }

namespace {
double combined(bool visual, bool semantic, double v, double s) {
  if (visual && semantic) return 0.5 * (v + s);
  if (visual) return v;
  if (semantic) return s;
  return 0.0;
}
}  // namespace

double MemoryGraph::goal_similarity(const ObjectNode& n) const {
  return combined(informative(n.visual) && informative(goal_.object_visual), has_semantic(n), n.visual_similarity,
                  n.semantic_similarity);
}

double MemoryGraph::recognition_visual(const ObjectNode& n) const {
  // The kept feature is one of the sightings, so the best is never below it.
  return options_.recognise_best_view ? n.best_visual_similarity : n.visual_similarity;
}

double MemoryGraph::recognition_similarity(const ObjectNode& n) const {
  return combined(informative(n.visual) && informative(goal_.object_visual), has_semantic(n), recognition_visual(n),
                  n.semantic_similarity);
}

int MemoryGraph::add_observation(const std::vector<float>& visual, const Pose& pose, int step) {
  int best = -1;
  double best_sim = -2.0;
  const double r2 = options_.observation_radius * options_.observation_radius;
  for (const auto& o : observations_) {
    if ((o.position - pose.position).squaredNorm() > r2) continue;
    const double s = cosine_similarity(o.visual, visual);
    if (s > best_sim) best_sim = s, best = o.id;
  }
  // Without an embedding every frame within the radius counts as seen before.
  const bool seen = best >= 0 && (visual.empty() || best_sim >= options_.observation_similarity);
  if (seen) {
    current_ = best;
    return best;
  }
  ObservationNode n;
  n.id = static_cast<int>(observations_.size());
  n.visual = visual;
  n.position = pose.position;
  n.yaw = pose.yaw();
  n.step = step;
  n.goal_similarity = cosine_similarity(visual, goal_.visual);
  observations_.push_back(std::move(n));
  if (current_ >= 0) temporal_edges_.emplace_back(current_, observations_.back().id);
  current_ = observations_.back().id;
  return current_;
}

namespace {
bool boxes_near(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b, double distance) {
  if (a.intersects(b)) return true;
  return (a.center() - b.center()).norm() <= distance;
}
}  // namespace

std::vector<int> MemoryGraph::add_objects(const std::vector<ObjectEvidence>& evidence, int observation, int step) {
  std::vector<int> ids;
  ids.reserve(evidence.size());
  for (const auto& e : evidence) {
    // The nearest compatible node: near in space and similar in appearance.
    int match = -1;
    double best = -1.0;
    for (const auto& n : objects_) {
      if (!boxes_near(n.box, e.box, options_.merge_distance)) continue;
      const double s = (n.visual.empty() || e.visual.empty()) ? 1.0 : cosine_similarity(n.visual, e.visual);
      if (s < options_.merge_similarity) continue;
      const double closeness = s - (n.box.center() - e.box.center()).norm();
      if (match < 0 || closeness > best) best = closeness, match = n.id;
    }
    if (match < 0) {
      ObjectNode n;
      n.id = static_cast<int>(objects_.size());
      n.box = e.box;
      n.first_step = step;
      objects_.push_back(std::move(n));
      match = objects_.back().id;
    } else {
      objects_[match].box.extend(e.box);
    }
    ObjectNode& n = objects_[match];
    ++n.sightings;
    n.last_step = step;
    if (!e.visual.empty())
      n.best_visual_similarity = std::max(n.sightings == 1 ? -1.0 : n.best_visual_similarity,
                                          cosine_similarity(e.visual, goal_.object_visual));
    // A sighting that shows too little of the object's surroundings (a box filling the frame,
    // its strips clipped by the image border) says nothing of them: a plain floor strip alone
    // matches most floors.
    if (!e.context.empty()) {
      const ContextMatch m = context_match(e.context, goal_.object_context, kContextStrips);
      if (m.strips >= context_strips_required())
        n.best_context_similarity = std::max(n.best_context_similarity, m.similarity);
    }
    // "If a corresponding node already exists, its features are updated using the detection
    // with the higher confidence score."
    const bool kept = n.sightings == 1 || e.detection.score > n.confidence;
    if (kept) {
      n.confidence = e.detection.score;
      n.visual = e.visual;
      n.visual_similarity = cosine_similarity(n.visual, goal_.object_visual);
    }
    auto vote = std::find_if(n.label_votes.begin(), n.label_votes.end(),
                             [&](const LabelVote& v) { return v.label == e.detection.label; });
    if (vote == n.label_votes.end()) {
      n.label_votes.push_back({e.detection.label, e.detection.label_id, e.semantic, 0.0});
      vote = n.label_votes.end() - 1;
    }
    vote->score += e.detection.score;
    // Ties go to the label seen first, so the order of equal votes cannot flip the winner.
    const LabelVote& winner =
        options_.vote_labels
            ? *std::max_element(n.label_votes.begin(), n.label_votes.end(),
                                [](const LabelVote& a, const LabelVote& b) { return a.score < b.score; })
            : *vote;
    if (options_.vote_labels || kept) {
      n.label = winner.label;
      n.label_id = winner.label_id;
      n.semantic = winner.semantic;
      n.semantic_similarity = cosine_similarity(n.semantic, goal_.semantic);
    }
    if (observation >= 0) link(match, observation);
    ids.push_back(match);
  }
  return ids;
}

void MemoryGraph::link(int object, int observation) {
  const double d = (objects_[object].box.center() - observations_.at(observation).position).norm();
  for (auto& e : object_edges_)
    if (e.object == object && e.observation == observation) {
      e.distance = d;  // the box grew: keep the edge feature current
      return;
    }
  if (d > options_.max_edge_distance) return;
  object_edges_.push_back({object, observation, d});
}

std::vector<int> MemoryGraph::objects_seen_from(int observation) const {
  std::vector<int> out;
  for (const auto& e : object_edges_)
    if (e.observation == observation) out.push_back(e.object);
  return out;
}

void MemoryGraph::write_json(std::ostream& out, bool features) const {
  using nlohmann::json;
  auto vec3 = [](const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); };
  json j;
  json goal{{"has_object", goal_.has_object}};
  if (goal_.has_object)
    goal["object"] = {{"label", goal_.object.label},
                      {"score", goal_.object.score},
                      {"box_px", {goal_.object.x0, goal_.object.y0, goal_.object.x1, goal_.object.y1}}};
  if (features) {
    goal["visual"] = goal_.visual;
    goal["object_visual"] = goal_.object_visual;
    goal["semantic"] = goal_.semantic;
  }
  j["goal"] = goal;
  j["current_observation"] = current_;
  json objs = json::array();
  for (const auto& n : objects_) {
    json o{{"id", n.id},
           {"label", n.label},
           {"label_id", n.label_id},
           {"box_min", vec3(n.box.min())},
           {"box_max", vec3(n.box.max())},
           {"confidence", n.confidence},
           {"sightings", n.sightings},
           {"first_step", n.first_step},
           {"last_step", n.last_step},
           {"visual_similarity", n.visual_similarity},
           {"semantic_similarity", n.semantic_similarity},
           {"best_visual_similarity", n.best_visual_similarity},
           {"best_context_similarity", n.best_context_similarity},
           {"goal_similarity", goal_similarity(n)}};
    if (features) {
      o["visual"] = n.visual;
      o["semantic"] = n.semantic;
    }
    objs.push_back(std::move(o));
  }
  j["objects"] = std::move(objs);
  json obs = json::array();
  for (const auto& n : observations_) {
    json o{{"id", n.id}, {"position", vec3(n.position)}, {"yaw", n.yaw}, {"step", n.step},
           {"goal_similarity", n.goal_similarity}};
    if (features) o["visual"] = n.visual;
    obs.push_back(std::move(o));
  }
  j["observations"] = std::move(obs);
  json edges = json::array();
  for (const auto& e : object_edges_) edges.push_back({{"object", e.object}, {"observation", e.observation}, {"distance", e.distance}});
  j["object_observation_edges"] = std::move(edges);
  json temporal = json::array();
  for (const auto& [a, b] : temporal_edges_) temporal.push_back({a, b});
  j["temporal_edges"] = std::move(temporal);
  out << j.dump() << "\n";
}

}  // namespace qnav

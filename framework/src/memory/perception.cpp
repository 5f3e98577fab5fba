#include "qnav/memory/perception.hpp"

#include <algorithm>
#include <cmath>

#include "qnav/error.hpp"
#include "qnav/memory/object_box.hpp"
#include "qnav/pipeline.hpp"

namespace qnav {

int goal_object_index(const std::vector<Detection>& dets, int width, int height, const MemoryOptions& options) {
  // Goal images are taken by a level camera facing the goal's centre with the goal wholly in
  // frame (the benchmark's goal-image filter, as habitat's InstanceImageNav does): the goal's
  // box is centred on the centre column, and it does not touch the image border. A camera
  // above a nightstand sees the coffee machine on it at the image centre too, so among the
  // boxes that qualify the largest wins, not the one nearest the centre.
  const float cx = 0.5f * width;
  const float margin = 1.0f;
  auto spans = [&](const Detection& d) { return d.x0 <= cx && cx < d.x1; };
  auto centred = [&](const Detection& d) {
    const float half = 0.5f * (d.x1 - d.x0);
    return half > 0 && std::abs(0.5f * (d.x0 + d.x1) - cx) <= options.goal_centre_tolerance * half;
  };
  auto inside = [&](const Detection& d) {
    return d.x0 >= margin && d.y0 >= margin && d.x1 <= width - margin && d.y1 <= height - margin;
  };
  auto largest = [&](auto&& accept) {
    int best = -1;
    for (int i = 0; i < static_cast<int>(dets.size()); ++i)
      if (accept(i) && (best < 0 || dets[i].area() > dets[best].area())) best = i;
    return best;
  };
  if (options.goal_object_centred) {
    const int best = largest([&](int i) { return centred(dets[i]) && inside(dets[i]); });
    return best >= 0 ? best : largest([&](int i) { return centred(dets[i]); });
  }
  int best = largest([&](int i) { return spans(dets[i]) && inside(dets[i]); });
  if (best < 0) best = largest([&](int i) { return spans(dets[i]); });
  if (best < 0) best = largest([](int) { return true; });
  return best;
}

std::vector<Detection> context_strips(const Detection& d, int width, int height, double scale) {
  const float sw = static_cast<float>(scale) * (d.x1 - d.x0), sh = static_cast<float>(scale) * (d.y1 - d.y0);
  auto strip = [&](float x0, float y0, float x1, float y1) {
    Detection s;
    s.label = d.label;
    s.label_id = d.label_id;
    s.score = d.score;
    s.x0 = std::clamp(x0, 0.0f, static_cast<float>(width));
    s.x1 = std::clamp(x1, 0.0f, static_cast<float>(width));
    s.y0 = std::clamp(y0, 0.0f, static_cast<float>(height));
    s.y1 = std::clamp(y1, 0.0f, static_cast<float>(height));
    if (s.x1 - s.x0 < 2.0f || s.y1 - s.y0 < 2.0f) s.x1 = s.x0, s.y1 = s.y0;
    return s;
  };
  return {strip(d.x0 - sw, d.y0, d.x0, d.y1), strip(d.x1, d.y0, d.x1 + sw, d.y1), strip(d.x0, d.y0 - sh, d.x1, d.y0),
          strip(d.x0, d.y1, d.x1, d.y1 + sh)};
}

std::vector<std::vector<float>> encode_contexts(ObjectEncoder& encoder, const ImageRGB& rgb,
                                                const std::vector<Detection>& detections, double scale) {
  std::vector<std::vector<float>> out(detections.size());
  std::vector<Detection> strips;
  std::vector<std::pair<size_t, int>> owner;  // (detection, strip) of each encoded strip
  for (size_t i = 0; i < detections.size(); ++i) {
    const auto s = context_strips(detections[i], rgb.width, rgb.height, scale);
    for (int k = 0; k < kContextStrips; ++k)
      if (s[k].area() > 0) strips.push_back(s[k]), owner.emplace_back(i, k);
  }
  if (strips.empty()) return out;
  auto feats = encoder.encode(rgb, strips);
  if (feats.size() != strips.size())
    throw Error("pipeline.object_encoder: returned " + std::to_string(feats.size()) + " features for " +
                std::to_string(strips.size()) + " context strips");
  const size_t dim = feats[0].size();
  for (size_t j = 0; j < feats.size(); ++j) {
    if (feats[j].size() != dim)
      throw Error("pipeline.object_encoder: returned features of " + std::to_string(feats[j].size()) + " and " +
                  std::to_string(dim) + " values for one frame");
    auto& c = out[owner[j].first];
    if (c.empty()) c.assign(dim * kContextStrips, 0.0f);
    std::copy(feats[j].begin(), feats[j].end(), c.begin() + static_cast<std::ptrdiff_t>(dim * owner[j].second));
  }
  return out;
}

Perception::Perception(Pipeline& pipeline, MemoryGraph& memory)
    : p_(pipeline), memory_(memory), camera_(pipeline.settings.camera.model()), shortcut_(pipeline.settings.shortcut) {}

bool Perception::active() const { return p_.detector != nullptr || p_.observation_encoder != nullptr; }

GoalDescription describe_goal(Pipeline& p, const ImageRGB& goal_image, std::uint64_t episode_seed,
                              std::vector<Detection>* kept) {
  GoalDescription goal;
  if (p.observation_encoder) goal.visual = p.observation_encoder->encode(goal_image);
  if (!p.detector) return goal;
  p.detector->reset(episode_seed);
  DetectorInput in;
  in.rgb = &goal_image;
  in.goal_image = true;
  std::vector<Detection> dets = p.detector->detect(in);
  const double min_score = p.settings.memory.min_detection_score;
  dets.erase(std::remove_if(dets.begin(), dets.end(), [&](const Detection& d) { return d.score < min_score; }),
             dets.end());
  const int g = goal_object_index(dets, goal_image.width, goal_image.height, p.settings.memory);
  if (g >= 0) {
    goal.has_object = true;
    goal.object = dets[g];
    if (p.object_encoder) {
      auto v = p.object_encoder->encode(goal_image, {dets[g]});
      if (v.size() != 1)
        throw Error("pipeline.object_encoder: returned " + std::to_string(v.size()) + " features for 1 detection");
      goal.object_visual = std::move(v[0]);
      if (p.settings.memory.context_scale > 0)
        goal.object_context =
            std::move(encode_contexts(*p.object_encoder, goal_image, {dets[g]}, p.settings.memory.context_scale)[0]);
    }
    if (p.label_encoder) goal.semantic = p.label_encoder->encode(dets[g].label);
  }
  if (kept) *kept = std::move(dets);
  return goal;
}

void Perception::reset(const ImageRGB& goal_image, std::uint64_t episode_seed) {
  memory_.reset();
  suspects_.clear();
  inspections_.clear();
  goal_image_ = goal_image;
  if (!active()) return;
  memory_.set_goal(describe_goal(p_, goal_image, episode_seed));
}

FramePerception Perception::observe(const Observation& obs, int step) {
  FramePerception out;
  if (!active()) return out;
  if (p_.observation_encoder) out.visual = p_.observation_encoder->encode(obs.rgb);
  out.observation_node = memory_.add_observation(out.visual, obs.pose, step);
  if (!p_.detector) return out;
  DetectorInput in;
  in.rgb = &obs.rgb;
  in.depth = &obs.depth;
  in.pose = &obs.pose;
  std::vector<Detection> dets = p_.detector->detect(in);
  std::vector<ObjectEvidence> evidence;
  const MemoryOptions& mo = memory_.options();
  for (auto& d : dets) {
    if (d.score < mo.min_detection_score) continue;
    const ObjectBoxEstimate box = estimate_object_box(d, obs.depth, obs.pose, camera_, mo);
    if (!box.valid || box.median_depth > mo.max_object_depth) continue;
    ObjectEvidence e;
    e.box = box.box;
    e.detection = std::move(d);
    evidence.push_back(std::move(e));
  }
  if (evidence.empty()) return out;
  out.detections.reserve(evidence.size());
  for (const auto& e : evidence) out.detections.push_back(e.detection);
  if (p_.object_encoder) {
    auto feats = p_.object_encoder->encode(obs.rgb, out.detections);
    if (feats.size() != evidence.size())
      throw Error("pipeline.object_encoder: returned " + std::to_string(feats.size()) + " features for " +
                  std::to_string(evidence.size()) + " detections");
    for (size_t i = 0; i < feats.size(); ++i) evidence[i].visual = std::move(feats[i]);
    if (mo.context_scale > 0 && !memory_.goal().object_context.empty()) {
      auto ctx = encode_contexts(*p_.object_encoder, obs.rgb, out.detections, mo.context_scale);
      for (size_t i = 0; i < ctx.size(); ++i) evidence[i].context = std::move(ctx[i]);
    }
  }
  if (p_.label_encoder)
    for (auto& e : evidence) e.semantic = p_.label_encoder->encode(e.detection.label);
  out.object_nodes = memory_.add_objects(evidence, out.observation_node, step);
  return out;
}

void Perception::update_shortcuts(const Observation& obs, FramePerception& frame) {
  if (!p_.detector || goal_image_.empty()) return;
  std::vector<std::pair<int, double>> found;  // (object node, goal similarity)
  auto usable = [&](int id) {
    return !(id < static_cast<int>(inspections_.size()) && inspections_[id] >= shortcut_.max_inspections);
  };
  if (shortcut_.match_trigger && p_.feature_matcher) {
    const MatchResult m = p_.feature_matcher->match(goal_image_, obs.rgb);
    frame.match_count = shortcut_.count_inliers ? m.inliers : m.matches;
    if (frame.match_count >= shortcut_.min_count) {
      // "The system retrieves the object layer node associated with the current observation
      // node whose visual feature r^obj_t exhibits the highest similarity to the target
      // feature r^obj_g."
      std::vector<int> candidates = memory_.objects_seen_from(memory_.current_observation());
      candidates.insert(candidates.end(), frame.object_nodes.begin(), frame.object_nodes.end());
      int best = -1;
      double best_sim = shortcut_.min_similarity;
      for (int id : candidates) {
        const double s = memory_.recognition_similarity(memory_.objects()[id]);
        if (usable(id) && s >= best_sim) best_sim = s, best = id;
      }
      if (best >= 0) found.emplace_back(best, best_sim);
    }
  }
  if (shortcut_.recognition_trigger)
    for (int id : frame.object_nodes) {
      const double s = memory_.recognition_similarity(memory_.objects()[id]);
      if (usable(id) && s >= shortcut_.recognition_similarity) found.emplace_back(id, s);
    }
  for (const auto& [id, sim] : found) {
    frame.shortcut_triggered = true;
    const ObjectNode& n = memory_.objects()[id];
    auto it = std::find_if(suspects_.begin(), suspects_.end(), [&](const SuspectedObject& s) { return s.object_node == id; });
    if (it == suspects_.end()) {
      suspects_.push_back({n.box, sim, id});
    } else {
      it->box = n.box;
      it->similarity = sim;
    }
  }
  std::stable_sort(suspects_.begin(), suspects_.end(),
                   [](const SuspectedObject& a, const SuspectedObject& b) { return a.similarity > b.similarity; });
  if (static_cast<int>(suspects_.size()) > shortcut_.max_suspects) suspects_.resize(shortcut_.max_suspects);
}

void Perception::insist(int object) {
  if (object < 0 || object >= static_cast<int>(memory_.objects().size())) return;
  if (object < static_cast<int>(inspections_.size())) inspections_[object] = 0;
  const ObjectNode& n = memory_.objects()[object];
  auto it = std::find_if(suspects_.begin(), suspects_.end(), [&](const SuspectedObject& s) { return s.object_node == object; });
  if (it != suspects_.end()) suspects_.erase(it);
  // First: generators that keep only the leading suspects still see it.
  suspects_.insert(suspects_.begin(), {n.box, memory_.recognition_similarity(n), object});
}

void Perception::inspected(int object) {
  if (object < 0) return;
  if (static_cast<int>(inspections_.size()) <= object) inspections_.resize(object + 1, 0);
  if (++inspections_[object] < shortcut_.max_inspections) return;
  suspects_.erase(std::remove_if(suspects_.begin(), suspects_.end(),
                                 [&](const SuspectedObject& s) { return s.object_node == object; }),
                  suspects_.end());
}

}  // namespace qnav

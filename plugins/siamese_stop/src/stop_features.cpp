#include "qnav/siamese_stop/stop_features.hpp"

#include <algorithm>
#include <cmath>

namespace qnav::siamese {

const char* scalar_name(int feature) {
  static const char* const names[] = {"observation_similarity", "object_similarity", "semantic_similarity",
                                      "detection_score",        "mask_share",        "median_depth",
                                      "box_distance",           "recognition_similarity", "context_similarity",
                                      "match_count"};
  static_assert(sizeof(names) / sizeof(names[0]) == kBaseScalars + 1);
  return feature >= 0 && feature <= kBaseScalars ? names[feature] : "unknown";
}

int detection_pixels(const Detection& d) {
  if (d.mask.empty()) return static_cast<int>(std::max(0.0f, d.area()));
  int n = 0;
  for (auto m : d.mask.data) n += m != 0;
  return n;
}

namespace {

// Calls f(u, v) for every pixel of the detection's mask within an image of width x height (every
// pixel of its box when it has no mask of that size).
template <class F>
void for_each_mask_pixel(const Detection& d, int width, int height, F&& f) {
  const int u0 = std::max(0, static_cast<int>(d.x0)), v0 = std::max(0, static_cast<int>(d.y0));
  const int u1 = std::min(width, static_cast<int>(std::ceil(d.x1)));
  const int v1 = std::min(height, static_cast<int>(std::ceil(d.y1)));
  const bool mask = !d.mask.empty() && d.mask.width == width && d.mask.height == height;
  for (int v = v0; v < v1; ++v)
    for (int u = u0; u < u1; ++u)
      if (!mask || *d.mask.at(u, v) != 0) f(u, v);
}

// Median valid depth under the mask (the box without one): how far the candidate is seen,
// independent of how well its 3D box was estimated.
double median_depth(const Detection& d, const DepthImage& depth, double fallback) {
  std::vector<float> z;
  for_each_mask_pixel(d, depth.width, depth.height, [&](int u, int v) {
    const float x = *depth.at(u, v);
    if (std::isfinite(x) && x > 0) z.push_back(x);
  });
  if (z.empty()) return fallback;
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  return z[z.size() / 2];
}

}  // namespace

double detection_share_on(const Detection& d, const InstanceImage& ids, int id) {
  if (ids.empty()) return 0.0;
  int on = 0, all = 0;
  for_each_mask_pixel(d, ids.width, ids.height, [&](int u, int v) {
    ++all;
    on += *ids.at(u, v) == id;
  });
  return all > 0 ? static_cast<double>(on) / all : 0.0;
}

FrameFeatures frame_features(const MemoryGraph& memory, const FramePerception& frame, const Observation& obs,
                             bool matcher, int match_count, double max_depth) {
  const GoalDescription& goal = memory.goal();
  FrameFeatures f;
  f.goal_observation = goal.visual;
  f.observation = frame.visual;
  f.goal_object = goal.object_visual;
  f.sizes.observation = static_cast<int>(frame.visual.size());
  f.sizes.matcher = matcher;
  // The object size comes from the goal object; a frame's nodes tell it when I_g showed none.
  f.sizes.object = static_cast<int>(goal.object_visual.size());
  const double obs_similarity = cosine_similarity(goal.visual, frame.visual);
  const double pixels = std::max(1, obs.rgb.width * obs.rgb.height);
  for (size_t i = 0; i < frame.detections.size() && i < frame.object_nodes.size(); ++i) {
    const ObjectNode& n = memory.objects().at(frame.object_nodes[i]);
    const Detection& d = frame.detections[i];
    CandidateFeatures c;
    c.object_node = n.id;
    c.object = n.visual;
    if (f.sizes.object == 0) f.sizes.object = static_cast<int>(n.visual.size());
    c.scalars.resize(scalar_count(matcher), 0.0f);
    c.scalars[kObservationSimilarity] = static_cast<float>(obs_similarity);
    c.scalars[kObjectSimilarity] = static_cast<float>(cosine_similarity(goal.object_visual, n.visual));
    c.scalars[kSemanticSimilarity] = static_cast<float>(cosine_similarity(goal.semantic, n.semantic));
    c.scalars[kDetectionScore] = d.score;
    c.scalars[kMaskShare] = static_cast<float>(detection_pixels(d) / pixels);
    c.scalars[kMedianDepth] = static_cast<float>(median_depth(d, obs.depth, max_depth));
    c.scalars[kBoxDistance] = static_cast<float>(std::sqrt(n.box.squaredExteriorDistance(obs.pose.position)));
    c.scalars[kRecognitionSimilarity] = static_cast<float>(memory.recognition_visual(n));
    c.scalars[kContextSimilarity] = static_cast<float>(std::max(-1.0, n.best_context_similarity));
    if (matcher) c.scalars[kMatchCount] = static_cast<float>(std::log1p(std::max(0, match_count)));
    c.description = n.label + " #" + std::to_string(n.id);
    f.candidates.push_back(std::move(c));
  }
  if (f.goal_object.empty() && f.sizes.object > 0) f.goal_object.assign(f.sizes.object, 0.0f);
  return f;
}

}  // namespace qnav::siamese

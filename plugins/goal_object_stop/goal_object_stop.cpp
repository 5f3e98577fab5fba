// stop_criterion "goal_object": stop when an object detected in the current frame is, by the
// memory graph, the goal instance and near enough. The object node the detection merged into
// must look like the goal object (visual similarity r^obj vs r^obj_g at least
// `min_visual_similarity`; the best sighting's unless memory.recognition_view is kept) and be
// of its kind (semantic similarity c^obj vs c^obj_g at least `min_semantic_similarity`, when
// both have label embeddings: a sofa of the goal chair's fabric must not stop the drone), its estimated 3D box within `max_distance` of the camera, and its
// mask large enough to count as "in view". With `min_context_similarity`, the surroundings of
// the node's best-matching sighting must also look like the goal object's surroundings in I_g
// (MemoryGraph's context similarity): an identical chair at another table is not the goal. A hand-set rule over the memory, beside the learned
// Siamese stop.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/memory/memory_graph.hpp"
#include "qnav/memory/perception.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/stop_criterion.hpp"

namespace {

class GoalObjectStop final : public qnav::StopCriterion {
 public:
  static qnav::ParamList parameters() {
    using qnav::param;
    return {
        param<double>("min_visual_similarity", 0.9, "visual similarity to the goal object needed to stop (r^obj)")
            .range(-1.0, 1.0),
        param<double>("min_semantic_similarity", 0.95,
                      "label-embedding similarity to the goal object needed to stop (c^obj; ignored without one)")
            .range(-1.0, 1.0),
        param<double>("min_context_similarity", 0.77,
                      "context similarity to the goal object's surroundings in I_g needed to stop (-1: off; "
                      "ignored without a goal context feature)")
            .range(-1.0, 1.0),
        param<bool>("context_required", true,
                    "a node never seen with enough of its surroundings (memory.context_min_strips) does not stop "
                    "the drone; false: it does, as when there is no context feature (the earlier rule)"),
        param<double>("related_semantic_similarity", 1.0,
                      "a node of a related label (label-embedding similarity at least this, below "
                      "min_semantic_similarity) also stops the drone when it looks like the goal object at "
                      "related_min_visual and its surroundings match at related_min_context: the detector may have "
                      "confused the goal's label in I_g (1: off)")
            .range(-1.0, 1.0),
        param<double>("related_min_visual", 0.97, "(related labels) visual similarity needed").range(-1.0, 1.0),
        param<double>("related_min_context", 0.85, "(related labels) context similarity needed").range(-1.0, 1.0),
        param<double>("max_distance", 0.0,
                      "stop only within this distance of the object's estimated box, m (0: task.success_distance - margin)")
            .range(0.0, 100),
        param<double>("margin", 0.2, "kept inside the success distance when max_distance is 0, m").range(0.0, 10),
        param<int>("min_pixels", 150, "mask (or box) pixels of the detection in the frame").range(1, 1000000),
        param<bool>("last_resort", false,
                    "when no action node is left, fly to the most goal-like object node and stop there "
                    "(StopCriterion::last_resort): of the goal's kind, surroundings not ruled out first, then the "
                    "highest visual similarity"),
        param<double>("last_resort_min_visual", 0.6, "(last resort) visual similarity a node needs to be chosen")
            .range(-1.0, 1.0),
        param<bool>("last_resort_view", false,
                    "(last resort) when I_g showed no goal object: fly to the observation node whose view is most "
                    "like I_g (cos r^obs, g^obs) and stop there"),
    };
  }
  GoalObjectStop(const qnav::Params& p, const qnav::PluginContext& ctx)
      : min_visual_(p.get_double("min_visual_similarity")),
        min_semantic_(p.get_double("min_semantic_similarity")),
        min_context_(p.get_double("min_context_similarity")),
        related_semantic_(p.get_double("related_semantic_similarity")),
        related_visual_(p.get_double("related_min_visual")),
        related_context_(p.get_double("related_min_context")),
        max_distance_(p.get_double("max_distance") > 0
                          ? p.get_double("max_distance")
                          : std::max(0.1, ctx.settings->task.success_distance - p.get_double("margin"))),
        min_pixels_(p.get_int("min_pixels")),
        context_required_(p.get<bool>("context_required")),
        last_resort_(p.get<bool>("last_resort")),
        last_resort_visual_(p.get_double("last_resort_min_visual")),
        last_resort_view_(p.get<bool>("last_resort_view")),
        key_(ctx.key_path) {}

  void reset(const qnav::ImageRGB&) override {}

  qnav::StopDecision decide(const qnav::StopInput& in) override {
    if (!in.memory || !in.perception)
      throw qnav::Error(key_ + ": the goal_object stop reads the memory graph; configure pipeline.detector (and the "
                               "encoders) so the loop builds one");
    qnav::StopDecision d;
    if (!in.memory->goal().has_object) {
      d.reason = "no goal object was detected in the goal image";
      if (debug_) std::fprintf(stderr, "goal_object: step %d: %s\n", in.step, d.reason.c_str());
      return d;
    }
    const qnav::FramePerception& f = *in.perception;
    double best = -2.0;
    std::string why = "no detection";
    for (size_t i = 0; i < f.detections.size() && i < f.object_nodes.size(); ++i) {
      const qnav::ObjectNode& n = in.memory->objects()[f.object_nodes[i]];
      const double s = in.memory->recognition_similarity(n);
      const double visual = in.memory->recognition_visual(n);
      const double dist = std::sqrt(n.box.squaredExteriorDistance(in.observation->pose.position));
      const int px = pixels(f.detections[i]);
      std::ostringstream os;
      os.precision(3);
      os << n.label << " #" << n.id << " visual " << visual << " semantic " << n.semantic_similarity
         << " context " << n.best_context_similarity << " at " << dist << " m, " << px << " px";
      // -1: no sighting showed enough of the node's surroundings. Without a goal context there is
      // no evidence either way; with one, the drone looks again from farther (context_required).
      const bool unseen = n.best_context_similarity <= -1.0;
      const bool context = unseen ? !(context_required_ && in.memory->has_context())
                                  : n.best_context_similarity >= min_context_;
      const bool semantic = of_goal_kind(*in.memory, n);
      // A related label: I_g's one detection of the goal may carry a confused label, while the
      // node's label is voted over several sightings; only a near-identical look in matching
      // surroundings stands in for the label.
      const bool related = in.memory->has_semantic(n) && n.semantic_similarity >= related_semantic_ &&
                           visual >= related_visual_ && n.best_context_similarity >= related_context_;
      const bool like = visual >= min_visual_ && (semantic || related) && context;
      if (debug_)
        std::fprintf(stderr, "goal_object: step %d at (%.2f, %.2f, %.2f): %s%s\n", in.step, in.observation->pose.position.x(),
                     in.observation->pose.position.y(), in.observation->pose.position.z(), os.str().c_str(),
                     like ? " [like]" : "");
      if (like && dist <= max_distance_ && px >= min_pixels_) {
        d.stop = true;
        d.confidence = s;
        d.reason = "goal object " + os.str();
        return d;
      }
      if (s > best) best = s, why = os.str();
    }
    d.confidence = std::max(0.0, best);
    d.reason = "best " + why;
    return d;
  }

  // The search found nothing to stop at and has nothing left to explore. Of the nodes of the
  // goal's kind, one whose surroundings matched I_g's (or were never seen) comes before one
  // whose surroundings did not (a twin elsewhere); among those, the best look.
  qnav::LastResort last_resort(const qnav::StopInput& in) override {
    qnav::LastResort r;
    if (!last_resort_ || !in.memory) return r;
    const qnav::MemoryGraph& m = *in.memory;
    if (!m.goal().has_object) {
      // Nothing to look for but the view itself: where the drone saw something most like I_g.
      if (!last_resort_view_ || m.goal().visual.empty()) return r;
      double best = -2.0;
      for (const qnav::ObservationNode& o : m.observations())
        if (o.goal_similarity > best) best = o.goal_similarity, r.observation_node = o.id;
      if (r.observation_node < 0) return r;
      std::ostringstream os;
      os.precision(3);
      os << "the view most like I_g (observation node #" << r.observation_node << ", similarity " << best
         << "; no goal object in I_g)";
      return described(r, os.str(), in.step);
    }
    int best_tier = -1;
    double best_visual = -2.0;
    for (const qnav::ObjectNode& n : m.objects()) {
      if (!of_goal_kind(m, n)) continue;
      const double visual = m.recognition_visual(n);
      if (visual < last_resort_visual_) continue;
      const bool ruled_out = n.best_context_similarity > -1.0 && n.best_context_similarity < min_context_;
      const int tier = ruled_out ? 0 : 1;
      if (tier > best_tier || (tier == best_tier && visual > best_visual)) {
        best_tier = tier, best_visual = visual, r.object_node = n.id;
      }
    }
    if (r.object_node < 0) return r;
    const qnav::ObjectNode& n = m.objects()[r.object_node];
    std::ostringstream os;
    os.precision(3);
    os << n.label << " #" << n.id << " visual " << best_visual << " semantic " << n.semantic_similarity << " context "
       << n.best_context_similarity << (best_tier == 0 ? " (surroundings unlike I_g's)" : "");
    return described(r, os.str(), in.step);
  }

 private:
  // The semantic test: of the goal object's kind, or no label embeddings to tell.
  bool of_goal_kind(const qnav::MemoryGraph& m, const qnav::ObjectNode& n) const {
    return !m.has_semantic(n) || n.semantic_similarity >= min_semantic_;
  }
  qnav::LastResort described(qnav::LastResort r, std::string reason, int step) const {
    r.reason = std::move(reason);
    if (debug_) std::fprintf(stderr, "goal_object: step %d: last resort %s\n", step, r.reason.c_str());
    return r;
  }
  static int pixels(const qnav::Detection& det) {
    if (det.mask.empty()) return static_cast<int>(det.area());
    int n = 0;
    for (auto m : det.mask.data) n += m != 0;
    return n;
  }
  double min_visual_, min_semantic_, min_context_, related_semantic_, related_visual_, related_context_, max_distance_;
  int min_pixels_;
  bool context_required_;
  bool last_resort_;
  double last_resort_visual_;
  bool last_resort_view_;
  std::string key_;
  bool debug_ = std::getenv("QNAV_DEBUG_STOP") != nullptr;  // one line per detection and decision on stderr
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::StopCriterion, GoalObjectStop, "goal_object",
                     "stop when a detected object node matches the goal object within the success distance")

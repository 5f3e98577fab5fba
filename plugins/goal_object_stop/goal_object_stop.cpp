// stop_criterion "goal_object": stop when an object detected in the current frame is, by the
// memory graph, the goal instance and near enough. The object node the detection merged into
// must be at least `min_similarity` similar to the goal object (MemoryGraph::goal_similarity:
// r^obj vs r^obj_g and c^obj vs c^obj_g), its estimated 3D box within `max_distance` of the
// camera, and its mask large enough to count as "in view". A hand-set rule over the memory,
// beside the learned Siamese stop.
#include <algorithm>
#include <cmath>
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
        param<double>("min_similarity", 0.8, "goal similarity of the detected object node needed to stop").range(-1.0, 1.0),
        param<double>("max_distance", 0.0,
                      "stop only within this distance of the object's estimated box, m (0: task.success_distance - margin)")
            .range(0.0, 100),
        param<double>("margin", 0.2, "kept inside the success distance when max_distance is 0, m").range(0.0, 10),
        param<int>("min_pixels", 150, "mask (or box) pixels of the detection in the frame").range(1, 1000000),
    };
  }
  GoalObjectStop(const qnav::Params& p, const qnav::PluginContext& ctx)
      : min_similarity_(p.get_double("min_similarity")),
        max_distance_(p.get_double("max_distance") > 0
                          ? p.get_double("max_distance")
                          : std::max(0.1, ctx.settings->task.success_distance - p.get_double("margin"))),
        min_pixels_(p.get_int("min_pixels")),
        key_(ctx.key_path) {}

  void reset(const qnav::ImageRGB&) override {}

  qnav::StopDecision decide(const qnav::StopInput& in) override {
    if (!in.memory || !in.perception)
      throw qnav::Error(key_ + ": the goal_object stop reads the memory graph; configure pipeline.detector (and the "
                               "encoders) so the loop builds one");
    qnav::StopDecision d;
    if (!in.memory->goal().has_object) {
      d.reason = "no goal object was detected in the goal image";
      return d;
    }
    const qnav::FramePerception& f = *in.perception;
    double best = -2.0;
    std::string why = "no detection";
    for (size_t i = 0; i < f.detections.size() && i < f.object_nodes.size(); ++i) {
      const qnav::ObjectNode& n = in.memory->objects()[f.object_nodes[i]];
      const double s = in.memory->goal_similarity(n);
      const double dist = std::sqrt(n.box.squaredExteriorDistance(in.observation->pose.position));
      const int px = pixels(f.detections[i]);
      if (s > best) {
        best = s;
        std::ostringstream os;
        os.precision(3);
        os << n.label << " #" << n.id << " similarity " << s << " at " << dist << " m, " << px << " px";
        why = os.str();
      }
      if (s >= min_similarity_ && dist <= max_distance_ && px >= min_pixels_) {
        d.stop = true;
        d.confidence = s;
        d.reason = "goal object " + why;
        return d;
      }
    }
    d.confidence = std::max(0.0, best);
    d.reason = "best " + why;
    return d;
  }

 private:
  static int pixels(const qnav::Detection& det) {
    if (det.mask.empty()) return static_cast<int>(det.area());
    int n = 0;
    for (auto m : det.mask.data) n += m != 0;
    return n;
  }
  double min_similarity_, max_distance_;
  int min_pixels_;
  std::string key_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::StopCriterion, GoalObjectStop, "goal_object",
                     "stop when a detected object node matches the goal object within the success distance")

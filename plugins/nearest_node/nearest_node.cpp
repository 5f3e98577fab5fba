// selection_policy "nearest": the action node with the shortest safe A* path from the current
// pose (ActionNode::path_length; the straight-line distance where a generator gave none). The
// classic nearest-frontier rule, for baselines such as frontier_centroids + nearest.
#include <cmath>

#include "qnav/plugin/register.hpp"
#include "qnav/stages/selection_policy.hpp"

namespace {

class NearestNode final : public qnav::SelectionPolicy {
 public:
  static qnav::ParamList parameters() {
    return {qnav::param<bool>("prefer_shortcut", true, "a shortcut node beats any exploration node"),
            qnav::param<double>("min_distance", 0.0, "nodes nearer than this are chosen only when nothing else is, m")
                .range(0.0, 100)};
  }
  NearestNode(const qnav::Params& p, const qnav::PluginContext&)
      : prefer_shortcut_(p.get<bool>("prefer_shortcut")), min_distance_(p.get_double("min_distance")) {}

  int select(const qnav::SelectionInput& in) override {
    int best = -1;
    double best_d = 0.0;
    for (int i = 0; i < static_cast<int>(in.nodes->size()); ++i) {
      const qnav::ActionNode& n = (*in.nodes)[i];
      double d = n.path_length >= 0 ? n.path_length : (n.viewpoint.position - in.pose.position).norm();
      if (d < min_distance_) d += 1e6;  // last resort
      if (best >= 0 && prefer_shortcut_ && n.kind != (*in.nodes)[best].kind) {
        if (n.kind == qnav::ActionNode::Kind::shortcut) best = i, best_d = d;
        continue;
      }
      if (best < 0 || d < best_d) best = i, best_d = d;
    }
    return best;
  }

 private:
  bool prefer_shortcut_;
  double min_distance_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::SelectionPolicy, NearestNode, "nearest", "the action node with the shortest safe A* path")

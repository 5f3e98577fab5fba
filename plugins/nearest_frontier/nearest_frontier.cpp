// node_generator "nearest_frontier": the classic frontier baseline on the exploration parts
// (qnav/exploration): incremental frontier voxels, PCL clusters with the PCA split, and the
// safe A* field. Each cluster gives one action node at a standoff point in front of its cell
// nearest to the drone, looking at the cluster, scored -D (D: safe A* length), so
// greedy_score or nearest picks the nearest frontier. The paper's viewpoint generation
// (Eq. 3) is frontier_viewpoints.
#include <algorithm>
#include <cmath>

#include "qnav/exploration/frontier.hpp"
#include "qnav/exploration/plugin_params.hpp"
#include "qnav/exploration/safe_path_field.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/node_generator.hpp"
#include "qnav/stages/occupancy_map.hpp"

namespace {

using namespace qnav::exploration;

class NearestFrontier final : public qnav::NodeGenerator {
 public:
  static qnav::ParamList parameters() {
    using qnav::param;
    return band_params() + clustering_params() + path_params() +
           qnav::ParamList{
               param<double>("standoff", 0.6, "viewpoints stay this far back from the frontier, m").range(0.0, 5),
               param<double>("min_distance", 0.5, "ignore clusters whose viewpoint is nearer than this, m").range(0.0, 10),
               param<int>("initial_spins", 3, "start each episode by turning 90 degrees in place this many times")
                   .range(0, 8),
               param<bool>("viewpoints_in_unknown", false,
                           "a viewpoint's body sphere may reach into unknown space (never into occupied space)"),
               param<double>("revisit_radius", 0.75,
                             "drop viewpoints this close to a place the drone already decided from, m (0: off)")
                   .range(0.0, 10),
               param<int>("spins", 4, "when no frontier gives a node, turn 90 degrees in place up to this many times")
                   .range(0, 100),
           };
  }

  NearestFrontier(const qnav::Params& p, const qnav::PluginContext& ctx)
      : path_(path_options(p, ctx)),
        tracker_(path_.min_z - p.get_double("frontier_margin"), path_.max_z + p.get_double("frontier_margin"),
                 clustering_options(p)),
        field_(path_),
        standoff_(p.get_double("standoff")),
        min_distance_(p.get_double("min_distance")),
        initial_spins_(p.get_int("initial_spins")),
        revisit_radius_(p.get_double("revisit_radius")),
        viewpoints_in_unknown_(p.get<bool>("viewpoints_in_unknown")),
        max_spins_(p.get_int("spins")) {}

  void reset() override {
    tracker_.reset();
    field_.reset();
    spins_ = 0;
    visited_.clear();
  }

  std::vector<qnav::ActionNode> generate(const qnav::NodeGenerationInput& in) override {
    if (!in.map || !in.observation) return {};
    const qnav::OccupancyMap& map = *in.map;
    const Eigen::Vector3d here = in.observation->pose.position;
    field_.sync(map, here);
    tracker_.update(map);
    // Frontiers that stay after their viewpoint was reached (unobservable from there) must not
    // draw the drone back forever: remember where it has been.
    visited_.push_back(here);
    if (in.step < initial_spins_) return {spin(in, 0.0)};  // a 90° wedge: look around first

    std::vector<qnav::ActionNode> nodes;
    for (const auto& [id, cluster] : tracker_.clusters()) {
      const Eigen::Vector3d near_cell = *std::min_element(
          cluster.samples.begin(), cluster.samples.end(),
          [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (a - here).norm() < (b - here).norm(); });
      // Back off from the frontier towards the drone until the body fits.
      const Eigen::Vector3d back = (here - near_cell).norm() > 1e-6 ? Eigen::Vector3d((here - near_cell).normalized())
                                                                    : Eigen::Vector3d::UnitX();
      for (double off = standoff_; off <= standoff_ + 1.0; off += 0.2) {
        Eigen::Vector3d vp = near_cell + back * off;
        vp.z() = std::clamp(vp.z(), path_.min_z, path_.max_z);
        vp = field_.snap(vp);
        const CellClass c = field_.cell_class_at(map, vp);
        if (c == CellClass::blocked || (c == CellClass::unknown && !viewpoints_in_unknown_)) continue;
        if ((vp - here).norm() < min_distance_) break;
        bool revisit = false;
        for (const auto& v : visited_) revisit |= (v - vp).norm() < revisit_radius_;
        if (revisit) break;
        qnav::ActionNode node;
        node.viewpoint.position = vp;
        node.viewpoint.yaw = std::atan2(cluster.centroid.y() - vp.y(), cluster.centroid.x() - vp.x());
        node.cluster = static_cast<int>(id);
        nodes.push_back(node);
        break;
      }
    }
    // D from one safe A* field; nodes it cannot reach keep the straight-line distance as a
    // lower bound (the planner may still find a way through space seen later).
    std::vector<Eigen::Vector3d> targets;
    for (const auto& n : nodes) targets.push_back(n.viewpoint.position);
    field_.update(map, here, targets);
    for (auto& n : nodes) {
      const double d = field_.distance(n.viewpoint.position);
      n.path_length = std::isfinite(d) ? d : (n.viewpoint.position - here).norm();
      n.viewpoint.score = -n.path_length - (std::isfinite(d) ? 0.0 : 1000.0);
    }
    // Nothing to fly to yet (a narrow first view): turn in place to see more.
    if (nodes.empty() && spins_ < max_spins_) {
      ++spins_;
      nodes.push_back(spin(in, -1e6));
    } else if (!nodes.empty()) {
      spins_ = 0;
    }
    return nodes;
  }

 private:
  static qnav::ActionNode spin(const qnav::NodeGenerationInput& in, double score) {
    qnav::ActionNode n;
    n.viewpoint.position = in.observation->pose.position;
    n.viewpoint.yaw = in.observation->pose.yaw() + M_PI / 2;
    n.viewpoint.score = score;
    n.path_length = 0.0;
    return n;
  }

  SafePathOptions path_;
  FrontierTracker tracker_;
  SafePathField field_;
  double standoff_, min_distance_;
  int initial_spins_;
  double revisit_radius_;
  bool viewpoints_in_unknown_;
  int max_spins_, spins_ = 0;
  std::vector<Eigen::Vector3d> visited_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::NodeGenerator, NearestFrontier, "nearest_frontier",
                     "one node per frontier cluster, at a standoff point nearest the drone (score -D)")

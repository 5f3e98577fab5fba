// node_generator "nearest_frontier": the classic frontier baseline. Frontier voxels (known
// free with an unknown 6-neighbour) are kept incrementally: only the region the map reports
// as changed since the last decision is rescanned. They are grouped into 26-connected
// clusters; each cluster large enough gives one action node, at the safe point nearest to the
// drone on the way to the cluster, looking at the cluster, scored -distance (so greedy_score
// picks the nearest frontier). The paper's viewpoint generation (Eq. 3) builds on this.
#include <algorithm>
#include <cmath>
#include <queue>
#include <unordered_map>
#include <unordered_set>

#include "qnav/planning/map_safety.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/node_generator.hpp"
#include "qnav/stages/occupancy_map.hpp"

namespace {

struct KeyHash {
  size_t operator()(const Eigen::Vector3i& k) const {
    return (static_cast<size_t>(k.x()) * 73856093u) ^ (static_cast<size_t>(k.y()) * 19349663u) ^
           (static_cast<size_t>(k.z()) * 83492791u);
  }
};
using KeySet = std::unordered_set<Eigen::Vector3i, KeyHash>;

class NearestFrontier final : public qnav::NodeGenerator {
 public:
  static qnav::ParamList parameters() {
    return {
        qnav::param<int>("min_cluster_size", 8, "smallest frontier cluster kept, voxels").range(1, 100000),
        qnav::param<double>("min_height", 0.4, "lowest viewpoint above the start floor level, m").range(0.0, 10),
        qnav::param<double>("max_height", 2.2, "highest viewpoint, m above the floor").range(0.1, 10),
        qnav::param<double>("floor_z", 0.0, "floor height of the scene, m"),
        qnav::param<double>("standoff", 0.6, "viewpoints stay this far back from the frontier, m").range(0.0, 5),
        qnav::param<double>("min_distance", 0.5, "ignore clusters whose viewpoint is nearer than this, m").range(0.0, 10),
        qnav::param<int>("initial_spins", 3, "start each episode by turning 90 degrees in place this many times")
            .range(0, 8),
        qnav::param<bool>("viewpoints_in_unknown", false,
                          "a viewpoint's body sphere may reach into unknown space (never into occupied space)"),
        qnav::param<double>("revisit_radius", 0.75,
                            "drop viewpoints this close to a place the drone already decided from, m (0: off)")
            .range(0.0, 10),
        qnav::param<int>("spins", 4, "when no frontier gives a node, turn 90 degrees in place up to this many times")
            .range(0, 100),
    };
  }

  NearestFrontier(const qnav::Params& p, const qnav::PluginContext& ctx)
      : min_cluster_(p.get_int("min_cluster_size")),
        min_z_(p.get_double("floor_z") + p.get_double("min_height")),
        max_z_(p.get_double("floor_z") + p.get_double("max_height")),
        standoff_(p.get_double("standoff")),
        min_distance_(p.get_double("min_distance")),
        radius_(ctx.settings->agent.body_radius + 0.1),
        initial_spins_(p.get_int("initial_spins")),
        revisit_radius_(p.get_double("revisit_radius")),
        viewpoints_in_unknown_(p.get<bool>("viewpoints_in_unknown")),
        max_spins_(p.get_int("spins")) {}

  void reset() override {
    frontier_.clear();
    seen_updates_ = 0;
    spins_ = 0;
    visited_.clear();
  }

  std::vector<qnav::ActionNode> generate(const qnav::NodeGenerationInput& in) override {
    if (!in.map) return {};
    const qnav::OccupancyMap& map = *in.map;
    const double res = map.resolution();
    update_frontier(map, res);
    const Eigen::Vector3d here = in.observation->pose.position;
    // Frontiers that stay after their viewpoint was reached (unobservable from there) must not
    // draw the drone back forever: remember where it has been.
    visited_.push_back(here);
    if (in.step < initial_spins_) {
      // A forward camera sees a 90 degree wedge: look around before choosing a frontier.
      qnav::ActionNode spin;
      spin.viewpoint.position = here;
      spin.viewpoint.yaw = in.observation->pose.yaw() + M_PI / 2;
      return {spin};
    }

    // 26-connected clusters of frontier voxels.
    KeySet left = frontier_;
    std::vector<qnav::ActionNode> nodes;
    qnav::MapSafety safety;
    safety.radius = radius_;
    safety.start = here;
    safety.min_z = min_z_;
    safety.max_z = max_z_;
    safety.unknown_is_free = viewpoints_in_unknown_;
    while (!left.empty()) {
      std::vector<Eigen::Vector3i> cluster;
      std::queue<Eigen::Vector3i> q;
      q.push(*left.begin());
      left.erase(left.begin());
      while (!q.empty()) {
        const Eigen::Vector3i k = q.front();
        q.pop();
        cluster.push_back(k);
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              auto it = left.find(k + Eigen::Vector3i(dx, dy, dz));
              if (it == left.end()) continue;
              q.push(*it);
              left.erase(it);
            }
      }
      if (static_cast<int>(cluster.size()) < min_cluster_) continue;
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      double nearest = 1e18;
      Eigen::Vector3d near_cell = Eigen::Vector3d::Zero();
      for (const auto& k : cluster) {
        const Eigen::Vector3d c = (k.cast<double>().array() + 0.5).matrix() * res;
        centroid += c;
        const double d = (c - here).norm();
        if (d < nearest) {
          nearest = d;
          near_cell = c;
        }
      }
      centroid /= static_cast<double>(cluster.size());
      // Back off from the frontier towards the drone until the body fits in known free space.
      const Eigen::Vector3d back = (here - near_cell).norm() > 1e-6 ? Eigen::Vector3d((here - near_cell).normalized())
                                                                    : Eigen::Vector3d::UnitX();
      for (double off = standoff_; off <= standoff_ + 1.0; off += 0.2) {
        Eigen::Vector3d vp = near_cell + back * off;
        vp.z() = std::clamp(vp.z(), min_z_, max_z_);
        if (!qnav::body_fits(map, vp, safety)) continue;
        const double dist = (vp - here).norm();
        if (dist < min_distance_) break;
        bool revisit = false;
        for (const auto& v : visited_) revisit |= (v - vp).norm() < revisit_radius_;
        if (revisit) break;
        qnav::ActionNode node;
        node.kind = qnav::ActionNode::Kind::exploration;
        node.viewpoint.position = vp;
        node.viewpoint.yaw = std::atan2(centroid.y() - vp.y(), centroid.x() - vp.x());
        node.viewpoint.score = -dist;
        nodes.push_back(node);
        break;
      }
    }
    // Nothing to fly to yet (a narrow first view): turn in place to see more.
    if (nodes.empty() && spins_ < max_spins_) {
      ++spins_;
      qnav::ActionNode spin;
      spin.viewpoint.position = here;
      spin.viewpoint.yaw = in.observation->pose.yaw() + M_PI / 2;
      spin.viewpoint.score = -1e6;
      nodes.push_back(spin);
    } else if (!nodes.empty()) {
      spins_ = 0;
    }
    return nodes;
  }

 private:
  // Re-examines the voxels of the region changed since the last decision.
  void update_frontier(const qnav::OccupancyMap& map, double res) {
    const std::uint64_t now = map.update_count();
    Eigen::AlignedBox3d region = map.changed_region(seen_updates_);
    seen_updates_ = now;
    if (region.isEmpty()) return;
    const Eigen::Vector3i lo = ((region.min().array() / res).floor() - 1).cast<int>();
    const Eigen::Vector3i hi = ((region.max().array() / res).floor() + 1).cast<int>();
    const int zlo = std::max(lo.z(), static_cast<int>(std::floor(min_z_ / res)) - 2);
    const int zhi = std::min(hi.z(), static_cast<int>(std::floor(max_z_ / res)) + 2);
    auto center = [res](const Eigen::Vector3i& k) { return Eigen::Vector3d((k.cast<double>().array() + 0.5) * res); };
    for (int z = zlo; z <= zhi; ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const Eigen::Vector3i k(x, y, z);
          bool is_frontier = false;
          if (map.state(center(k)) == qnav::VoxelState::free) {
            static const Eigen::Vector3i n6[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
            for (const auto& d : n6)
              if (map.state(center(k + d)) == qnav::VoxelState::unknown) {
                is_frontier = true;
                break;
              }
          }
          if (is_frontier) frontier_.insert(k);
          else frontier_.erase(k);
        }
  }

  int min_cluster_;
  double min_z_, max_z_, standoff_, min_distance_, radius_;
  int initial_spins_;
  double revisit_radius_;
  std::vector<Eigen::Vector3d> visited_;
  bool viewpoints_in_unknown_;
  int max_spins_, spins_ = 0;
  KeySet frontier_;
  std::uint64_t seen_updates_ = 0;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::NodeGenerator, NearestFrontier, "nearest_frontier",
                     "one node per frontier cluster, at the nearest safe standoff point (score -distance)")

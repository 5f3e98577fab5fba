// node_generator "match_approach": when the current view matches the goal image (a feature
// matcher finds enough correspondences), one shortcut node in front of the matched surface:
// the matched keypoints are back-projected with depth, and the node sits `standoff` metres
// from their median 3D point on the line to the drone, looking at it. A simple stand-in for
// the paper's shortcut nodes (Eq. 4) until object retrieval exists.
#include <algorithm>
#include <cmath>
#include <vector>

#include "qnav/config/settings.hpp"
#include "qnav/planning/map_safety.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/feature_matcher.hpp"
#include "qnav/stages/node_generator.hpp"

namespace {

class MatchApproach final : public qnav::NodeGenerator {
 public:
  static qnav::ParamList parameters() {
    return {
        qnav::plugin_param<qnav::FeatureMatcher>("matcher", "orb", "matcher comparing the goal image with the view"),
        qnav::param<int>("min_count", 20, "correspondences that count as seeing the goal").range(1, 100000),
        qnav::param<double>("standoff", 1.0, "distance kept from the matched surface, m").range(0.2, 5),
        qnav::param<double>("score", 100.0, "score of the node (above any exploration node)"),
        qnav::param<double>("reached_distance", 0.5,
                            "a node this close to the drone is an approach already flown: it is not offered, nor any "
                            "node this close to one, for the rest of the episode, m; 0: always offered")
            .range(0.0, 5),
    };
  }

  MatchApproach(const qnav::Params& p, const qnav::PluginContext& ctx)
      : matcher_(ctx.create<qnav::FeatureMatcher>(p.get<qnav::StageConfig>("matcher"))),
        min_count_(p.get_int("min_count")),
        standoff_(p.get_double("standoff")),
        score_(p.get_double("score")),
        reached_distance_(p.get_double("reached_distance")),
        camera_(ctx.settings->camera.model()),
        radius_(ctx.settings->agent.body_radius + 0.05) {}  // from voxel boxes, as the planners keep

  void reset() override { reached_.clear(); }

  std::vector<qnav::ActionNode> generate(const qnav::NodeGenerationInput& in) override {
    if (!in.goal_image || in.goal_image->empty()) return {};
    const qnav::Observation& o = *in.observation;
    const qnav::MatchResult m = matcher_->match(*in.goal_image, o.rgb);
    if (std::max(m.inliers, m.inliers > 0 ? 0 : m.matches) < min_count_ || m.points_b.empty()) return {};
    // Back-project the matched points (body frame: x forward, y left, z up).
    std::vector<double> xs, ys, zs;
    const Eigen::Matrix3d R = o.pose.orientation.toRotationMatrix();
    for (const auto& pt : m.points_b) {
      const int u = static_cast<int>(pt.x() + 0.5f), v = static_cast<int>(pt.y() + 0.5f);
      if (u < 0 || v < 0 || u >= o.depth.width || v >= o.depth.height) continue;
      const float z = *o.depth.at(u, v);
      if (!std::isfinite(z) || z <= 0) continue;
      const Eigen::Vector3d b(z, -(u - camera_.cx) / camera_.fx * z, -(v - camera_.cy) / camera_.fy * z);
      const Eigen::Vector3d w = o.pose.position + R * b;
      xs.push_back(w.x());
      ys.push_back(w.y());
      zs.push_back(w.z());
    }
    if (xs.size() < 3) return {};
    auto median = [](std::vector<double>& v) {
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      return v[v.size() / 2];
    };
    const Eigen::Vector3d target(median(xs), median(ys), median(zs));
    Eigen::Vector3d back = o.pose.position - target;
    back.z() = 0;
    if (back.norm() < 1e-6) return {};
    back.normalize();
    qnav::ActionNode node;
    node.kind = qnav::ActionNode::Kind::shortcut;
    node.viewpoint.position = target + back * standoff_;
    node.viewpoint.position.z() = o.pose.position.z();
    node.viewpoint.yaw = std::atan2(-back.y(), -back.x());
    node.viewpoint.score = score_;
    // The drone already stands where the node would put it and the episode went on (the stop
    // did not end it): flying there again changes nothing, and a policy that prefers shortcut
    // nodes would take it decision after decision without moving (a view that matches the goal
    // image falsely, or the goal seen from where the stop does not hold).
    if (reached_distance_ > 0) {
      const auto near = [&](const Eigen::Vector3d& p) { return (p - node.viewpoint.position).norm() <= reached_distance_; };
      if (near(o.pose.position)) reached_.push_back(node.viewpoint.position);
      if (std::any_of(reached_.begin(), reached_.end(), near)) return {};
    }
    if (in.map) {
      qnav::MapSafety safety;
      safety.radius = radius_;
      safety.start = o.pose.position;
      if (!qnav::body_fits(*in.map, node.viewpoint.position, safety)) return {};
    }
    return {node};
  }

 private:
  std::unique_ptr<qnav::FeatureMatcher> matcher_;
  int min_count_;
  double standoff_, score_, reached_distance_;
  std::vector<Eigen::Vector3d> reached_;  // approach viewpoints the drone stood at this episode
  qnav::CameraModel camera_;
  double radius_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::NodeGenerator, MatchApproach, "match_approach",
                     "a shortcut node in front of the surface that matches the goal image")

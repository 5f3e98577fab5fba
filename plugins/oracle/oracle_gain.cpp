// selection_policy "oracle_gain" (oracle): the greedy choice among the offered action nodes with
// each exploration node's IG replaced by the true one, the voxels unknown to the online map that
// the camera would actually see from the viewpoint: the simulator's noise-free depth image at
// the viewpoint's pose, each pixel's ray walked through the map up to the surface it hits (or
// the map's range), every unknown voxel it crosses counted once. The score is the same utility
// as the generator's (viewpoints.*: Eq. 3's sum or the discounted one) with the true IG in it;
// shortcut nodes keep their priority, as in greedy_score.
//
// What it is for: an upper reference for the exploration benchmark with the candidates held
// fixed. Eq. 3's IG counts unknown voxels up to the first occupied one, so unknown space behind
// unseen walls counts; the difference between this policy and greedy_score on the same nodes is
// what a perfect IG estimate would buy (docs/exploration.md).
#include <cmath>
#include <limits>

#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/exploration/cylinder_sampling.hpp"
#include "qnav/exploration/frontier.hpp"
#include "qnav/exploration/plugin_params.hpp"
#include "qnav/exploration/viewpoint_scoring.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/mapping/depth_endpoints.hpp"
#include "qnav/mapping/voxel_traversal.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/occupancy_map.hpp"
#include "qnav/stages/selection_policy.hpp"

namespace {

class OracleGain final : public qnav::SelectionPolicy {
 public:
  static qnav::ParamList parameters() {
    using qnav::param;
    return {
        param<int>("pixel_stride", 4, "every n-th pixel's ray is walked (in both image directions)").range(1, 64),
        param<bool>("prefer_shortcut", true, "a shortcut node beats any exploration node"),
    };
  }

  OracleGain(const qnav::Params& p, const qnav::PluginContext& ctx)
      : truth_(ctx.ground_truth),
        stride_(p.get_int("pixel_stride")),
        prefer_shortcut_(p.get<bool>("prefer_shortcut")),
        camera_(ctx.settings->camera.model()),
        max_range_(ctx.settings->map.max_range),
        weights_(qnav::exploration::viewpoint_weights(*ctx.settings)) {
    if (!truth_) throw qnav::Error("oracle_gain needs an environment with ground truth");
  }

  int select(const qnav::SelectionInput& in) override {
    const std::vector<qnav::ActionNode>& nodes = *in.nodes;
    int best = -1;
    double best_score = -std::numeric_limits<double>::infinity();
    if (prefer_shortcut_)
      for (int i = 0; i < static_cast<int>(nodes.size()); ++i)
        if (nodes[i].kind == qnav::ActionNode::Kind::shortcut && nodes[i].viewpoint.score > best_score) {
          best = i;
          best_score = nodes[i].viewpoint.score;
        }
    if (best >= 0) return best;
    if (!in.map) return -1;
    const double yaw_now = in.pose.yaw();
    for (int i = 0; i < static_cast<int>(nodes.size()); ++i) {
      const qnav::ActionNode& n = nodes[i];
      double score = n.viewpoint.score;
      if (n.kind == qnav::ActionNode::Kind::exploration) {
        const double d = n.path_length >= 0 && std::isfinite(n.path_length) ? n.path_length
                                                                             : (n.viewpoint.position - in.pose.position).norm();
        score = weights_.exploration(true_gain(*in.map, n.viewpoint),
                                     qnav::exploration::yaw_change(yaw_now, n.viewpoint.yaw), d);
      }
      if (score > best_score) {
        best = i;
        best_score = score;
      }
    }
    return best;
  }

 private:
  // Unknown voxels of `map` that the camera at `v` would see: each walked ray stops at the true
  // surface (whose voxel the frame would mark occupied, so it counts) or at the map's range.
  double true_gain(const qnav::OccupancyMap& map, const qnav::Viewpoint& v) {
    qnav::Pose pose;
    pose.position = v.position;
    pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(v.yaw, Eigen::Vector3d::UnitZ()));
    const qnav::DepthImage depth = truth_->depth_image(pose);
    if (depth.width == 0) throw qnav::Error("oracle_gain: the environment renders no depth image (GroundTruth::depth_image)");
    qnav::depth_endpoints(depth, pose, camera_, max_range_, stride_, rays_);
    const double res = map.resolution();
    seen_.clear();
    // The voxels each ray crosses (the integration's own traversal), its end voxel included.
    auto walk = [&](const Eigen::Vector3d& end) {
      qnav::traverse_voxels(rays_.origin, end, res, /*include_end=*/true, [&](const Eigen::Vector3i& key) {
        if (map.voxel_state(key) == qnav::VoxelState::unknown) seen_.insert(key);
        return true;
      });
    };
    for (const auto& e : rays_.hits) walk(e);
    for (const auto& e : rays_.clears) walk(e);
    return static_cast<double>(seen_.size());
  }

  const qnav::GroundTruth* truth_;
  int stride_;
  bool prefer_shortcut_;
  qnav::CameraModel camera_;
  double max_range_;
  qnav::exploration::ViewpointWeights weights_;
  qnav::DepthEndpoints rays_;
  qnav::exploration::KeySet seen_;  // unknown voxels counted for the viewpoint being scored
};

}  // namespace

QNAV_REGISTER_ORACLE_PLUGIN(qnav::SelectionPolicy, OracleGain, "oracle_gain",
                            "oracle: the best action node scored with the true information gain (rendered depth)")

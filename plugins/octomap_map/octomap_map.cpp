// occupancy_map "octomap": an OctoMap OcTree with FUEL-like log-odds (p_hit 0.65, p_miss 0.35,
// clamping 0.12-0.97) filled from depth frames. Integration does not use OctoMap's
// insertPointCloud: each frame casts one ray per distinct endpoint voxel and applies the key
// updates in one batch (a voxel hit in this frame is never also cleared by it). Readings with
// no return (NaN) or beyond max_range clear space up to max_range without adding a hit; zero
// (too near to measure) readings are skipped.
// The tree holds the log-odds; a dense byte mirror of the voxel states around the first pose
// answers state() in O(1), since frontier detection and planning ask it millions of times.
#include <octomap/OcTree.h>

#include <cmath>
#include <deque>
#include <unordered_set>

#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/occupancy_map.hpp"

namespace {

class OctomapMap final : public qnav::OccupancyMap {
 public:
  static qnav::ParamList parameters() {
    return {
        qnav::param<double>("resolution", 0.1, "voxel size, m (base.yaml: ${map.resolution})").range(0.01, 2.0),
        qnav::param<double>("max_range", 4.5, "readings are integrated up to this range, m").range(0.1, 50),
        qnav::param<double>("p_hit", 0.65, "occupancy probability of a hit").range(0.5, 1.0),
        qnav::param<double>("p_miss", 0.35, "occupancy probability of a pass-through").range(0.0, 0.5),
        qnav::param<double>("clamp_min", 0.12, "lower clamping probability").range(0.0, 0.5),
        qnav::param<double>("clamp_max", 0.97, "upper clamping probability").range(0.5, 1.0),
        qnav::param<int>("pixel_stride", 1, "use every n-th pixel in each direction").range(1, 16),
        qnav::param<std::vector<double>>("mirror_extent", std::vector<double>{40.0, 40.0, 8.0},
                                         "size of the dense state mirror centred on the first pose, m (x, y, z)")
            .at_least(0.0),
    };
  }

  OctomapMap(const qnav::Params& p, const qnav::PluginContext&)
      : tree_(p.get_double("resolution")),
        max_range_(p.get_double("max_range")),
        stride_(p.get_int("pixel_stride")) {
    const auto& e = p.get<std::vector<double>>("mirror_extent");
    if (e.size() != 3) throw qnav::ConfigError(p.key_path() + ".mirror_extent: expected three sizes [x, y, z]");
    extent_ = Eigen::Vector3d(e[0], e[1], e[2]);
    tree_.setProbHit(p.get_double("p_hit"));
    tree_.setProbMiss(p.get_double("p_miss"));
    tree_.setClampingThresMin(p.get_double("clamp_min"));
    tree_.setClampingThresMax(p.get_double("clamp_max"));
  }

  void reset() override {
    tree_.clear();
    mirror_.clear();
    known_.setEmpty();
    updates_ = 0;
    history_.clear();
  }

  void integrate(const qnav::DepthImage& depth, const qnav::Pose& pose, const qnav::CameraModel& cam) override {
    const Eigen::Matrix3d R = pose.orientation.toRotationMatrix();
    const Eigen::Vector3d o = pose.position;
    const octomap::point3d origin(static_cast<float>(o.x()), static_cast<float>(o.y()), static_cast<float>(o.z()));
    octomap::OcTreeKey origin_key;
    if (!tree_.coordToKeyChecked(origin, origin_key)) return;
    if (mirror_.empty()) allocate_mirror(o);
    // Distinct endpoint voxels: hits (a surface within range) and clears (no valid reading).
    std::unordered_set<octomap::OcTreeKey, octomap::OcTreeKey::KeyHash> hits, ends;
    Eigen::AlignedBox3d box(o, o);
    for (int v = 0; v < depth.height; v += stride_)
      for (int u = 0; u < depth.width; u += stride_) {
        const float z = *depth.at(u, v);
        // Ray direction in the body frame with unit forward component (z-depth along it).
        const Eigen::Vector3d dir_b(1.0, -(u - cam.cx) / cam.fx, -(v - cam.cy) / cam.fy);
        const double norm = dir_b.norm();
        // 0 (or below min_depth): a surface too near to measure; it says nothing about the
        // space along the ray, so the ray is skipped rather than cleared through the surface.
        if (std::isfinite(z) && z <= cam.min_depth) continue;
        const bool valid = std::isfinite(z) && z * norm <= max_range_;
        const double range = valid ? z * norm : max_range_;
        const Eigen::Vector3d end = o + R * (dir_b / norm) * range;
        octomap::OcTreeKey key;
        if (!tree_.coordToKeyChecked(octomap::point3d(static_cast<float>(end.x()), static_cast<float>(end.y()),
                                                      static_cast<float>(end.z())), key))
          continue;
        (valid ? hits : ends).insert(key);
        box.extend(end);
      }
    // One ray per distinct endpoint; free keys collected once.
    std::unordered_set<octomap::OcTreeKey, octomap::OcTreeKey::KeyHash> free;
    octomap::KeyRay ray;
    auto trace = [&](const octomap::OcTreeKey& k, bool include_end) {
      const octomap::point3d end = tree_.keyToCoord(k);
      if (!tree_.computeRayKeys(origin, end, ray)) return;
      for (const auto& f : ray) free.insert(f);
      if (include_end) free.insert(k);
    };
    for (const auto& k : hits) trace(k, false);
    for (const auto& k : ends) trace(k, true);
    for (const auto& k : free)
      if (!hits.count(k)) mirror(k, tree_.updateNode(k, false, true));  // lazy: inner nodes once, below
    for (const auto& k : hits) mirror(k, tree_.updateNode(k, true, true));
    tree_.updateInnerOccupancy();
    known_.extend(box);
    ++updates_;
    history_.emplace_back(updates_, box);
    if (history_.size() > 256) history_.pop_front();
  }

  qnav::VoxelState state(const Eigen::Vector3d& p) const override {
    if (!mirror_.empty()) {
      const Eigen::Vector3i c = ((p - mirror_origin_) / tree_.getResolution()).array().floor().cast<int>();
      if ((c.array() >= 0).all() && (c.array() < mirror_dims_.array()).all())
        return static_cast<qnav::VoxelState>(mirror_[index(c)]);
    }
    const octomap::OcTreeNode* n =
        tree_.search(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    if (!n) return qnav::VoxelState::unknown;
    return tree_.isNodeOccupied(n) ? qnav::VoxelState::occupied : qnav::VoxelState::free;
  }

  double resolution() const override { return tree_.getResolution(); }
  Eigen::AlignedBox3d known_bounds() const override { return known_; }
  std::uint64_t update_count() const override { return updates_; }

  Eigen::AlignedBox3d changed_region(std::uint64_t since) const override {
    if (since >= updates_) return Eigen::AlignedBox3d();
    if (history_.empty() || history_.front().first > since + 1) return known_;
    Eigen::AlignedBox3d box;
    box.setEmpty();
    for (const auto& [count, b] : history_)
      if (count > since) box.extend(b);
    return box;
  }

 private:
  void allocate_mirror(const Eigen::Vector3d& centre) {
    const double res = tree_.getResolution();
    // Aligned with the tree's voxels: octomap voxel i spans [i*res - ..., ...) around key 32768.
    const octomap::OcTreeKey k0 = tree_.coordToKey(octomap::point3d(
        static_cast<float>(centre.x() - 0.5 * extent_.x()), static_cast<float>(centre.y() - 0.5 * extent_.y()),
        static_cast<float>(centre.z() - 0.5 * extent_.z())));
    const octomap::point3d c0 = tree_.keyToCoord(k0);
    mirror_key0_ = k0;
    mirror_origin_ = Eigen::Vector3d(c0.x(), c0.y(), c0.z()) - Eigen::Vector3d::Constant(0.5 * res);
    mirror_dims_ = (extent_ / res).array().ceil().cast<int>().max(1);
    mirror_.assign(static_cast<size_t>(mirror_dims_.prod()), static_cast<std::uint8_t>(qnav::VoxelState::unknown));
  }
  size_t index(const Eigen::Vector3i& c) const {
    return (static_cast<size_t>(c.z()) * mirror_dims_.y() + c.y()) * mirror_dims_.x() + c.x();
  }
  void mirror(const octomap::OcTreeKey& k, const octomap::OcTreeNode* n) {
    if (!n) return;
    const Eigen::Vector3i c(static_cast<int>(k[0]) - mirror_key0_[0], static_cast<int>(k[1]) - mirror_key0_[1],
                            static_cast<int>(k[2]) - mirror_key0_[2]);
    if ((c.array() < 0).any() || (c.array() >= mirror_dims_.array()).any()) return;
    mirror_[index(c)] = static_cast<std::uint8_t>(tree_.isNodeOccupied(n) ? qnav::VoxelState::occupied : qnav::VoxelState::free);
  }

  octomap::OcTree tree_;
  double max_range_;
  int stride_;
  Eigen::Vector3d extent_;
  std::vector<std::uint8_t> mirror_;
  octomap::OcTreeKey mirror_key0_;
  Eigen::Vector3d mirror_origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i mirror_dims_ = Eigen::Vector3i::Zero();
  Eigen::AlignedBox3d known_;
  std::uint64_t updates_ = 0;
  std::deque<std::pair<std::uint64_t, Eigen::AlignedBox3d>> history_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::OccupancyMap, OctomapMap, "octomap",
                     "OctoMap OcTree, FUEL log-odds, one ray per distinct endpoint voxel per frame")

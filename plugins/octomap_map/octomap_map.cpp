// occupancy_map "octomap": an OctoMap OcTree with FUEL-like log-odds (p_hit 0.65, p_miss 0.35,
// clamping 0.12-0.97) filled from depth frames. Integration does not use OctoMap's
// insertPointCloud: each frame casts one ray per distinct endpoint voxel and applies the key
// updates in one batch (a voxel hit in this frame is never also cleared by it). Depth cleaning
// (qnav/mapping/depth_endpoints.hpp) is shared with the voxel_grid backend: NaN or beyond
// max_range clears space up to max_range only, zero (too near to measure) is skipped.
// The tree holds the log-odds; a dense byte mirror of the voxel states around the first pose
// answers state() in O(1), since frontier detection and planning ask it millions of times.
// Beside the mirror, each 2x2x2 block of voxels keeps the tree node whose children are its
// leaves, so a frame updates a leaf it has seen before without two descents from the root
// (OcTree::updateNode searches, then descends again), and a new leaf beside a known one is
// created under that parent; the update itself is OctoMap's own. The free keys of a ray are
// those of OcTree::computeRayKeys, walked in place (ray_walk.hpp).
#include <octomap/OcTree.h>

#include <unordered_set>

#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/mapping/depth_endpoints.hpp"
#include "qnav/mapping/log_odds.hpp"
#include "qnav/mapping/update_history.hpp"
#include "qnav/mapping/voxel_traversal.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/occupancy_map.hpp"
#include "ray_walk.hpp"

namespace {

class OctomapMap final : public qnav::OccupancyMap {
 public:
  static qnav::ParamList parameters() {
    qnav::ParamList list = qnav::occupancy_model_params();
    list.insert(list.end(), {
        qnav::param<int>("inner_update_interval", 0,
                         "frames between refreshes of the tree's inner-node occupancy; 0: never (queries read leaves, "
                         "only a copy of the tree for other OctoMap tools needs them)")
            .range(0, 1000),
        qnav::param<std::vector<double>>("mirror_extent", std::vector<double>{30.0, 30.0, 6.0},
                                         "size of the dense state mirror centred on the first pose, m (x, y, z)")
            .at_least(0.0),
    });
    return list;
  }

  OctomapMap(const qnav::Params& p, const qnav::PluginContext&)
      : tree_(p.get_double("resolution")),
        max_range_(p.get_double("max_range")),
        stride_(p.get_int("pixel_stride")),
        inner_interval_(p.get_int("inner_update_interval")) {
    const auto& e = p.get<std::vector<double>>("mirror_extent");
    if (e.size() != 3) throw qnav::ConfigError(p.key_path() + ".mirror_extent: expected three sizes [x, y, z]");
    extent_ = Eigen::Vector3d(e[0], e[1], e[2]);
    const double cells = (extent_ / p.get_double("resolution")).array().ceil().prod();
    if (cells > 2e8)
      throw qnav::ConfigError(p.key_path() + ".mirror_extent: " + std::to_string(static_cast<long long>(cells)) +
                              " voxels is more than the 2e8 the state mirror should hold; lower it or raise resolution");
    tree_.setProbHit(p.get_double("p_hit"));
    tree_.setProbMiss(p.get_double("p_miss"));
    tree_.setClampingThresMin(p.get_double("clamp_min"));
    tree_.setClampingThresMax(p.get_double("clamp_max"));
  }

  void reset() override {
    tree_.clear();
    mirror_.clear();
    stamp_.clear();
    parents_.clear();
    history_.clear();
    frames_since_inner_ = 0;
    outside_mirror_ = false;
  }

  void integrate(const qnav::DepthImage& depth, const qnav::Pose& pose, const qnav::CameraModel& cam) override {
    const Eigen::Vector3d o = pose.position;
    const octomap::point3d origin(static_cast<float>(o.x()), static_cast<float>(o.y()), static_cast<float>(o.z()));
    octomap::OcTreeKey origin_key;
    if (!tree_.coordToKeyChecked(origin, origin_key)) return;
    if (mirror_.empty()) allocate_mirror(o);
    qnav::depth_endpoints(depth, pose, cam, max_range_, stride_, rays_);
    new_frame();
    // Distinct endpoint voxels: hits (a surface within range), then clears (no valid reading).
    hit_keys_.clear();
    end_keys_.clear();
    free_keys_.clear();
    octomap::OcTreeKey key;
    auto to_key = [&](const Eigen::Vector3d& e) {
      return tree_.coordToKeyChecked(
          octomap::point3d(static_cast<float>(e.x()), static_cast<float>(e.y()), static_cast<float>(e.z())), key);
    };
    // Neighbouring pixels mostly end in the voxel of the pixel before: that one is marked already.
    octomap::OcTreeKey last(0, 0, 0);
    bool have_last = false;
    for (const auto& e : rays_.hits) {
      if (!to_key(e)) continue;
      if (have_last && key == last) continue;
      last = key;
      have_last = true;
      if (mark(key, kHit)) hit_keys_.push_back(key);
    }
    for (const auto& e : rays_.clears)
      if (to_key(e) && !has(key, kHit) && mark(key, kEnd)) end_keys_.push_back(key);
    // One ray per distinct endpoint (the keys of OctoMap's computeRayKeys, walked in place);
    // each free key collected once, never one hit in this frame.
    for (const auto& k : hit_keys_) trace_free(origin, origin_key, k, false);
    for (const auto& k : end_keys_) trace_free(origin, origin_key, k, true);
    // Lazy updates: inner nodes are refreshed below, every inner_update_interval frames, or
    // never (0, the default). Queries read leaves (the mirror, or OcTree::search, which never
    // returns a stale inner node of a tree that is not pruned), and a leaf's update never reads
    // its parent (lazy updates do not prune, so OctoMap never expands a pruned node from its
    // parent's value): only a copy of the tree for other tools needs them. The refresh cost 4%
    // of an episode's CPU time (docs/evaluation_at_scale.md).
    for (const auto& k : free_keys_) mirror(k, update(k, false));
    for (const auto& k : hit_keys_) mirror(k, update(k, true));
    if (inner_interval_ > 0 && ++frames_since_inner_ >= inner_interval_) {
      tree_.updateInnerOccupancy();
      frames_since_inner_ = 0;
    }
    history_.record(rays_.bounds, std::move(changed_));
    changed_.clear();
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

  qnav::VoxelState voxel_state(const Eigen::Vector3i& key) const override {
    if (!mirror_.empty()) {
      const Eigen::Vector3i c(key.x() + 32768 - mirror_key0_[0], key.y() + 32768 - mirror_key0_[1],
                              key.z() + 32768 - mirror_key0_[2]);
      if ((c.array() >= 0).all() && (c.array() < mirror_dims_.array()).all())
        return static_cast<qnav::VoxelState>(mirror_[index(c)]);
    }
    return state(qnav::voxel_center(key, tree_.getResolution()));
  }

  double resolution() const override { return tree_.getResolution(); }
  Eigen::AlignedBox3d known_bounds() const override { return history_.known(); }
  std::uint64_t update_count() const override { return history_.count(); }
  Eigen::AlignedBox3d changed_region(std::uint64_t since) const override { return history_.changed_since(since); }
  // Exact inside the dense mirror; changes outside it are reported by changed_region() only,
  // so the list is offered only while nothing was integrated outside the mirror.
  bool changed_voxels(std::uint64_t since, std::vector<Eigen::Vector3i>& out) const override {
    return !outside_mirror_ && history_.changed_voxels_since(since, out);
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
    mirror_.assign(static_cast<size_t>(mirror_dims_.x()) * static_cast<size_t>(mirror_dims_.y()) *
                       static_cast<size_t>(mirror_dims_.z()),
                   static_cast<std::uint8_t>(qnav::VoxelState::unknown));
    stamp_.assign(mirror_.size(), 0u);
    tag_ = 0;
    // Blocks on the tree's own 2x2x2 grouping (even keys first), covering the mirror.
    for (int a = 0; a < 3; ++a) block_key0_[a] = mirror_key0_[a] & ~1;
    block_dims_ = (mirror_dims_.array() + 1) / 2 + 1;
    parents_.assign(static_cast<size_t>(block_dims_.x()) * static_cast<size_t>(block_dims_.y()) *
                        static_cast<size_t>(block_dims_.z()),
                    nullptr);
  }
  // OcTree::updateNode(k, occupied, lazy = true), the same log-odds arithmetic on the same
  // leaf, reaching a known leaf through its parent. Tree nodes are never freed here (lazy
  // updates do not prune, and nothing else prunes or deletes) until reset() clears the tree
  // and the parents with it, so a kept parent pointer stays valid.
  octomap::OcTreeNode* update(const octomap::OcTreeKey& k, bool occupied) {
    const Eigen::Vector3i b((static_cast<int>(k[0]) - block_key0_[0]) >> 1, (static_cast<int>(k[1]) - block_key0_[1]) >> 1,
                            (static_cast<int>(k[2]) - block_key0_[2]) >> 1);
    if ((b.array() < 0).any() || (b.array() >= block_dims_.array()).any()) return tree_.updateNode(k, occupied, true);
    octomap::OcTreeNode*& parent =
        parents_[(static_cast<size_t>(b.z()) * block_dims_.y() + b.y()) * block_dims_.x() + b.x()];
    if (parent) {
      // The child index of a leaf under its parent: the lowest bit of each key coordinate.
      const unsigned pos = (k[0] & 1u) | ((k[1] & 1u) << 1) | ((k[2] & 1u) << 2);
      if (tree_.nodeChildExists(parent, pos)) {
        octomap::OcTreeNode* leaf = tree_.getNodeChild(parent, pos);
        // updateNode's early abort (a leaf already at the clamp the update pushes towards),
        // then its updateNodeLogOdds.
        const float change = occupied ? tree_.getProbHitLog() : tree_.getProbMissLog();
        const float value = leaf->getLogOdds();
        if ((change >= 0 && value >= tree_.getClampingThresMaxLog()) ||
            (change <= 0 && value <= tree_.getClampingThresMinLog()))
          return leaf;
        tree_.updateNodeLogOdds(leaf, change);
        return leaf;
      }
      // A new leaf beside known ones: what updateNodeRecurs does at the last level for a child
      // that does not exist under a parent that has children (never a pruned node here):
      // createNodeChild, then updateNodeLogOdds on the new node (log-odds 0), without the
      // descent from the root.
      octomap::OcTreeNode* leaf = tree_.createNodeChild(parent, pos);
      tree_.updateNodeLogOdds(leaf, occupied ? tree_.getProbHitLog() : tree_.getProbMissLog());
      return leaf;
    }
    // The block's first leaf: OctoMap's own update, then its parent is kept.
    octomap::OcTreeNode* leaf = tree_.updateNode(k, occupied, true);
    parent = tree_.search(k, tree_.getTreeDepth() - 1);
    return leaf;
  }
  // The free keys of the ray from `origin` to the centre of voxel `end_key`, as
  // OcTree::computeRayKeys gives them (ray_walk.hpp), each marked as it is walked instead of
  // being written to a KeyRay and read back (a fifth of the map's time on the benchmark flight).
  void trace_free(const octomap::point3d& origin, const octomap::OcTreeKey& origin_key, const octomap::OcTreeKey& end_key,
                  bool include_end) {
    // The key's place in the stamp array, moved with each step (mark_unless() for keys
    // outside it): what stamp_of() computes from the key, without recomputing it.
    int c[3] = {0, 0, 0};
    size_t at = 0;
    const long stride[3] = {1, mirror_dims_.x(), static_cast<long>(mirror_dims_.x()) * mirror_dims_.y()};
    const bool inside = qnav::octomap_ray::walk_ray(
        tree_, origin, origin_key, tree_.keyToCoord(end_key), [&](const octomap::OcTreeKey& f, int axis, int step) {
          if (axis < 0) {
            for (int a = 0; a < 3; ++a) c[a] = static_cast<int>(f[a]) - mirror_key0_[a];
            at = index(Eigen::Vector3i(c[0], c[1], c[2]));
          } else {
            c[axis] += step;
            at += step * stride[axis];
          }
          const bool in_mirror = static_cast<unsigned>(c[0]) < static_cast<unsigned>(mirror_dims_.x()) &&
                                 static_cast<unsigned>(c[1]) < static_cast<unsigned>(mirror_dims_.y()) &&
                                 static_cast<unsigned>(c[2]) < static_cast<unsigned>(mirror_dims_.z());
          if (in_mirror ? set_unless(this_frame(stamp_[at]), kFree, kHit) : mark_unless(f, kFree, kHit))
            free_keys_.push_back(f);
        });
    if (inside && include_end && mark(end_key, kFree)) free_keys_.push_back(end_key);
  }
  using KeySet = std::unordered_set<octomap::OcTreeKey, octomap::OcTreeKey::KeyHash>;
  // Per-frame flags of a key: a stamp array beside the mirror, hash sets outside it.
  static constexpr std::uint32_t kHit = 1, kEnd = 2, kFree = 4, kFlagBits = 3;
  void new_frame() {
    if (++tag_ >= (1u << (32 - kFlagBits))) {
      std::fill(stamp_.begin(), stamp_.end(), 0u);
      tag_ = 1;
    }
    for (auto& f : outside_flags_) f.clear();
  }
  std::uint32_t* stamp_of(const octomap::OcTreeKey& k) {
    const Eigen::Vector3i c(static_cast<int>(k[0]) - mirror_key0_[0], static_cast<int>(k[1]) - mirror_key0_[1],
                            static_cast<int>(k[2]) - mirror_key0_[2]);
    if ((c.array() < 0).any() || (c.array() >= mirror_dims_.array()).any()) return nullptr;
    return &this_frame(stamp_[index(c)]);
  }
  // A stamp with this frame's tag (flags of an earlier frame cleared).
  std::uint32_t& this_frame(std::uint32_t& s) const {
    if ((s >> kFlagBits) != tag_) s = tag_ << kFlagBits;
    return s;
  }
  // Sets `flag` on a stamp of this frame unless it has `flag` or `unless`; true if it set it.
  static bool set_unless(std::uint32_t& s, std::uint32_t flag, std::uint32_t unless) {
    if (s & (flag | unless)) return false;
    s |= flag;
    return true;
  }
  KeySet& outside(std::uint32_t flag) { return outside_flags_[flag == kHit ? 0 : flag == kEnd ? 1 : 2]; }
  bool has(const octomap::OcTreeKey& k, std::uint32_t flag) {
    if (std::uint32_t* s = stamp_of(k)) return (*s & flag) != 0;
    return outside(flag).count(k) > 0;
  }
  // Sets the flag; true if it was not set yet.
  bool mark(const octomap::OcTreeKey& k, std::uint32_t flag) {
    if (std::uint32_t* s = stamp_of(k)) return set_unless(*s, flag, 0);
    return outside(flag).insert(k).second;
  }
  // mark(k, flag) for a key without `unless`, with one look-up of its stamp: !has(k, unless) && mark(k, flag).
  bool mark_unless(const octomap::OcTreeKey& k, std::uint32_t flag, std::uint32_t unless) {
    if (std::uint32_t* s = stamp_of(k)) return set_unless(*s, flag, unless);
    return outside(unless).count(k) == 0 && outside(flag).insert(k).second;
  }
  size_t index(const Eigen::Vector3i& c) const {
    return (static_cast<size_t>(c.z()) * mirror_dims_.y() + c.y()) * mirror_dims_.x() + c.x();
  }
  void mirror(const octomap::OcTreeKey& k, const octomap::OcTreeNode* n) {
    if (!n) return;
    const Eigen::Vector3i c(static_cast<int>(k[0]) - mirror_key0_[0], static_cast<int>(k[1]) - mirror_key0_[1],
                            static_cast<int>(k[2]) - mirror_key0_[2]);
    if ((c.array() < 0).any() || (c.array() >= mirror_dims_.array()).any()) {
      outside_mirror_ = true;
      return;
    }
    const auto s = static_cast<std::uint8_t>(tree_.isNodeOccupied(n) ? qnav::VoxelState::occupied : qnav::VoxelState::free);
    std::uint8_t& m = mirror_[index(c)];
    if (m != s) {
      m = s;
      // Keys as floor(p / resolution): OctoMap's keys are offset by 2^15.
      changed_.emplace_back(static_cast<int>(k[0]) - 32768, static_cast<int>(k[1]) - 32768, static_cast<int>(k[2]) - 32768);
    }
  }

  octomap::OcTree tree_;
  double max_range_;
  int stride_;
  int inner_interval_, frames_since_inner_ = 0;
  Eigen::Vector3d extent_;
  std::vector<std::uint8_t> mirror_;
  octomap::OcTreeKey mirror_key0_;
  Eigen::Vector3d mirror_origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i mirror_dims_ = Eigen::Vector3i::Zero();
  qnav::UpdateHistory history_;
  bool outside_mirror_ = false;
  std::vector<Eigen::Vector3i> changed_;
  // Per-frame scratch, kept to avoid reallocating.
  qnav::DepthEndpoints rays_;
  std::vector<octomap::OcTreeKey> hit_keys_, end_keys_, free_keys_;
  std::vector<std::uint32_t> stamp_;  // (frame tag << kFlagBits) | flags, beside the mirror
  std::vector<octomap::OcTreeNode*> parents_;  // per 2x2x2 block: the leaves' parent, or null
  Eigen::Vector3i block_key0_ = Eigen::Vector3i::Zero(), block_dims_ = Eigen::Vector3i::Zero();
  std::uint32_t tag_ = 0;
  KeySet outside_flags_[3];
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::OccupancyMap, OctomapMap, "octomap",
                     "OctoMap OcTree, FUEL log-odds, one ray per distinct endpoint voxel per frame")

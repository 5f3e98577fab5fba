// occupancy_map "voxel_grid": the same occupancy semantics as "octomap" (log-odds hit/miss
// updates with clamping, occupied at log-odds >= 0, one ray per distinct endpoint voxel per
// frame, a voxel hit in a frame not cleared by it, the shared depth cleaning) in a dense
// array of voxels over a fixed extent centred on the first pose. No tree to walk or rebalance:
// updates and queries are array accesses, which is what the planning loop asks for millions
// of times per decision. Space outside the extent stays unknown: rays ending beyond it clear
// what they cross inside and stop at its border.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/mapping/depth_endpoints.hpp"
#include "qnav/mapping/log_odds.hpp"
#include "qnav/mapping/update_history.hpp"
#include "qnav/mapping/voxel_traversal.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/occupancy_map.hpp"

namespace {

double logit(double p) { return std::log(p / (1.0 - p)); }

class VoxelGridMap final : public qnav::OccupancyMap {
 public:
  static qnav::ParamList parameters() {
    qnav::ParamList list = qnav::occupancy_model_params();
    list.push_back(
        qnav::param<std::vector<double>>("extent", std::vector<double>{30.0, 30.0, 6.0},
                                         "size of the grid centred on the first pose, m (x, y, z)")
            .at_least(0.1));
    return list;
  }

  VoxelGridMap(const qnav::Params& p, const qnav::PluginContext&)
      : res_(p.get_double("resolution")),
        max_range_(p.get_double("max_range")),
        stride_(p.get_int("pixel_stride")),
        hit_(static_cast<float>(logit(p.get_double("p_hit")))),
        miss_(static_cast<float>(logit(std::max(1e-6, p.get_double("p_miss"))))),
        lo_(static_cast<float>(logit(std::max(1e-6, p.get_double("clamp_min"))))),
        hi_(static_cast<float>(logit(std::min(1 - 1e-6, p.get_double("clamp_max"))))) {
    const auto& e = p.get<std::vector<double>>("extent");
    if (e.size() != 3) throw qnav::ConfigError(p.key_path() + ".extent: expected three sizes [x, y, z]");
    dims_ = (Eigen::Vector3d(e[0], e[1], e[2]) / res_).array().ceil().cast<int>().max(1);
    const double cells = static_cast<double>(dims_.x()) * dims_.y() * dims_.z();
    if (cells > 2e8)
      throw qnav::ConfigError(p.key_path() + ".extent: " + std::to_string(static_cast<long long>(cells)) +
                              " voxels is more than the 2e8 a dense grid should hold; lower it or raise resolution");
  }

  void reset() override {
    logodds_.clear();
    state_.clear();
    stamp_.clear();
    history_.clear();
  }

  void integrate(const qnav::DepthImage& depth, const qnav::Pose& pose, const qnav::CameraModel& cam) override {
    if (!pose.position.allFinite()) return;
    if (state_.empty()) allocate(pose.position);
    if (!inside(qnav::voxel_key(pose.position, res_) - key0_)) return;
    qnav::depth_endpoints(depth, pose, cam, max_range_, stride_, rays_);
    if (++tag_ >= (1u << (32 - kFlagBits))) {  // tags fill the bits above the flags; start over with a cleared stamp array
      std::fill(stamp_.begin(), stamp_.end(), 0u);
      tag_ = 1;
    }
    const std::uint32_t mark = tag_ << kFlagBits;
    // Distinct endpoint voxels of this frame.
    hit_cells_.clear();
    end_keys_.clear();
    // Rays ending outside the grid still clear what they cross inside it: they are traced
    // (without an end update) until they leave it.
    // A distinct endpoint voxel is kept once: hits first (a voxel hit is never also a clear end).
    auto endpoint = [&](const Eigen::Vector3d& p, bool hit) {
      const Eigen::Vector3i k = qnav::voxel_key(p, res_);
      if (!inside(k - key0_)) {
        end_keys_.push_back({k, false});
        return;
      }
      std::uint32_t& s = stamp_[index(k - key0_)];
      if ((s >> kFlagBits) != tag_) s = mark;
      if (s & (hit ? kHit : (kHit | kEnd))) return;
      s |= hit ? kHit : kEnd;
      if (hit) hit_cells_.push_back(index(k - key0_));
      end_keys_.push_back({k, !hit});
    };
    for (const auto& p : rays_.hits) endpoint(p, true);
    for (const auto& p : rays_.clears) endpoint(p, false);
    // One ray per distinct endpoint voxel, from the sensor to its centre; each free voxel is
    // updated once per frame.
    const Eigen::Vector3d o = pose.position;
    for (const auto& [k, include_end] : end_keys_) {
      qnav::traverse_voxels(o, qnav::voxel_center(k, res_), res_, include_end, [&](const Eigen::Vector3i& v) {
        const Eigen::Vector3i c = v - key0_;
        if (!inside(c)) return false;  // left the grid: nothing further along is stored
        const size_t i = index(c);
        std::uint32_t& s = stamp_[i];
        if ((s >> kFlagBits) != tag_) s = mark;
        if (!(s & (kHit | kFree))) {
          s |= kFree;
          update(i, miss_);
        }
        return true;
      });
    }
    for (const size_t i : hit_cells_) update(i, hit_);
    history_.record(rays_.bounds, std::move(changed_));
    changed_.clear();
  }

  qnav::VoxelState state(const Eigen::Vector3d& p) const override {
    if (state_.empty()) return qnav::VoxelState::unknown;
    const Eigen::Vector3i c = qnav::voxel_key(p, res_) - key0_;
    if (!inside(c)) return qnav::VoxelState::unknown;
    return static_cast<qnav::VoxelState>(state_[index(c)]);
  }

  qnav::VoxelState voxel_state(const Eigen::Vector3i& key) const override {
    const Eigen::Vector3i c = key - key0_;
    if (state_.empty() || !inside(c)) return qnav::VoxelState::unknown;
    return static_cast<qnav::VoxelState>(state_[index(c)]);
  }

  qnav::MapRayHit cast_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                           double max_range) const override {
    // The base implementation, but without a virtual call per voxel.
    qnav::MapRayHit out;
    const double n = direction.norm();
    if (state_.empty() || !(n > 0) || !(max_range > 0) || !origin.allFinite()) return out;
    const Eigen::Vector3d dir = direction / n;
    qnav::traverse_voxels(origin, origin + dir * max_range, res_, true, [&](const Eigen::Vector3i& k) {
      const Eigen::Vector3i c = k - key0_;
      const auto s = inside(c) ? static_cast<qnav::VoxelState>(state_[index(c)]) : qnav::VoxelState::unknown;
      if (s == qnav::VoxelState::occupied) {
        out.hit = true;
        out.voxel = k;
        out.distance = qnav::voxel_entry_distance(origin, dir, k, res_);
        return false;
      }
      if (s == qnav::VoxelState::unknown) ++out.unknown_crossed;
      return true;
    });
    return out;
  }

  double resolution() const override { return res_; }
  Eigen::AlignedBox3d known_bounds() const override { return history_.known(); }
  std::uint64_t update_count() const override { return history_.count(); }
  Eigen::AlignedBox3d changed_region(std::uint64_t since) const override { return history_.changed_since(since); }
  bool changed_voxels(std::uint64_t since, std::vector<Eigen::Vector3i>& out) const override {
    return history_.changed_voxels_since(since, out);
  }

 private:
  static constexpr std::uint32_t kHit = 1, kFree = 2, kEnd = 4, kFlagBits = 3;

  void allocate(const Eigen::Vector3d& centre) {
    key0_ = qnav::voxel_key(centre, res_) - dims_ / 2;
    const size_t n = static_cast<size_t>(dims_.x()) * dims_.y() * dims_.z();
    logodds_.assign(n, 0.0f);
    state_.assign(n, static_cast<std::uint8_t>(qnav::VoxelState::unknown));
    stamp_.assign(n, 0u);
    tag_ = 0;
  }
  bool inside(const Eigen::Vector3i& c) const { return (c.array() >= 0).all() && (c.array() < dims_.array()).all(); }
  size_t index(const Eigen::Vector3i& c) const {
    return (static_cast<size_t>(c.z()) * dims_.y() + c.y()) * dims_.x() + c.x();
  }
  // OctoMap's updateNode: a first observation starts from log-odds 0.
  void update(size_t i, float delta) {
    const float l = std::clamp(logodds_[i] + delta, lo_, hi_);
    logodds_[i] = l;
    const auto s = static_cast<std::uint8_t>(l >= 0.0f ? qnav::VoxelState::occupied : qnav::VoxelState::free);
    if (state_[i] != s) {
      state_[i] = s;
      changed_.push_back(key_of(i));
    }
  }
  Eigen::Vector3i key_of(size_t i) const {
    const int x = static_cast<int>(i % dims_.x());
    const int y = static_cast<int>((i / dims_.x()) % dims_.y());
    const int z = static_cast<int>(i / (static_cast<size_t>(dims_.x()) * dims_.y()));
    return key0_ + Eigen::Vector3i(x, y, z);
  }

  double res_, max_range_;
  int stride_;
  float hit_, miss_, lo_, hi_;
  Eigen::Vector3i dims_, key0_ = Eigen::Vector3i::Zero();
  std::vector<float> logodds_;
  std::vector<std::uint8_t> state_;
  std::vector<std::uint32_t> stamp_;  // (frame tag << kFlagBits) | kHit | kFree | kEnd
  std::uint32_t tag_ = 0;
  qnav::UpdateHistory history_;
  qnav::DepthEndpoints rays_;
  std::vector<size_t> hit_cells_;
  std::vector<Eigen::Vector3i> changed_;  // voxels whose state this frame changed
  std::vector<std::pair<Eigen::Vector3i, bool>> end_keys_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::OccupancyMap, VoxelGridMap, "voxel_grid",
                     "dense log-odds voxel grid with the octomap semantics, one ray per distinct endpoint voxel")

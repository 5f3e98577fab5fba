#pragma once
// A hand-built occupancy map for the exploration tests (a test double: the product maps are
// the octomap and voxel_grid plugins). Voxel k spans [k*res, (k+1)*res); everything not set
// is unknown. set() records the changed box like a real integration does.
#include <map>

#include "qnav/mapping/update_history.hpp"
#include "qnav/mapping/voxel_traversal.hpp"
#include "qnav/stages/occupancy_map.hpp"

namespace qnav::test {

class TestGrid final : public OccupancyMap {
 public:
  explicit TestGrid(double res = 0.1) : res_(res) {}
  void reset() override {
    cells_.clear();
    history_.clear();
  }
  void integrate(const DepthImage&, const Pose&, const CameraModel&) override {}
  VoxelState state(const Eigen::Vector3d& p) const override {
    const Eigen::Vector3i k = voxel_key(p, res_);
    auto it = cells_.find({k.x(), k.y(), k.z()});
    return it == cells_.end() ? VoxelState::unknown : it->second;
  }
  double resolution() const override { return res_; }
  Eigen::AlignedBox3d known_bounds() const override { return history_.known(); }
  std::uint64_t update_count() const override { return history_.count(); }
  Eigen::AlignedBox3d changed_region(std::uint64_t since) const override { return history_.changed_since(since); }

  // Sets every voxel whose centre lies in [lo, hi] (metres) to `s`.
  void set(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, VoxelState s) {
    const Eigen::Vector3i a = voxel_key(lo, res_), b = voxel_key(hi, res_);
    for (int z = a.z(); z <= b.z(); ++z)
      for (int y = a.y(); y <= b.y(); ++y)
        for (int x = a.x(); x <= b.x(); ++x) {
          const Eigen::Vector3d c = voxel_center({x, y, z}, res_);
          if ((c.array() < lo.array()).any() || (c.array() > hi.array()).any()) continue;
          if (s == VoxelState::unknown) cells_.erase({x, y, z});
          else cells_[{x, y, z}] = s;
        }
    history_.record(Eigen::AlignedBox3d(lo, hi));
  }

 private:
  double res_;
  std::map<std::array<int, 3>, VoxelState> cells_;
  UpdateHistory history_;
};

}  // namespace qnav::test

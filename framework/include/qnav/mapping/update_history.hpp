#pragma once
// The bookkeeping behind OccupancyMap::update_count() and changed_region(): the box each
// integration touched, for the last few hundred integrations.
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <utility>
#include <vector>

namespace qnav {

class UpdateHistory {
 public:
  void clear() {
    count_ = 0;
    boxes_.clear();
    voxels_.clear();
    kept_voxels_ = 0;
    known_.setEmpty();
  }
  // One integration: the box it touched and the voxels whose state it changed.
  void record(const Eigen::AlignedBox3d& box, std::vector<Eigen::Vector3i> changed = {}) {
    ++count_;
    known_.extend(box);
    boxes_.emplace_back(count_, box);
    if (boxes_.size() > kKept) boxes_.pop_front();
    kept_voxels_ += changed.size();
    voxels_.emplace_back(count_, std::move(changed));
    while (voxels_.size() > kKept || (kept_voxels_ > kMaxVoxels && voxels_.size() > 1)) {
      kept_voxels_ -= voxels_.front().second.size();
      voxels_.pop_front();
    }
  }
  // Appends the voxels changed after `since`; false when they are no longer all kept.
  bool changed_voxels_since(std::uint64_t since, std::vector<Eigen::Vector3i>& out) const {
    if (since >= count_) return true;
    if (voxels_.empty() || voxels_.front().first > since + 1) return false;
    for (const auto& [n, v] : voxels_)
      if (n > since) out.insert(out.end(), v.begin(), v.end());
    return true;
  }
  std::uint64_t count() const { return count_; }
  const Eigen::AlignedBox3d& known() const { return known_; }
  // The union of the boxes recorded after `since`; all that is known when `since` is too old.
  Eigen::AlignedBox3d changed_since(std::uint64_t since) const {
    Eigen::AlignedBox3d box;
    box.setEmpty();
    if (since >= count_) return box;
    if (boxes_.empty() || boxes_.front().first > since + 1) return known_;
    for (const auto& [n, b] : boxes_)
      if (n > since) box.extend(b);
    return box;
  }

 private:
  static constexpr size_t kKept = 256;
  static constexpr size_t kMaxVoxels = 4000000;  // about 48 MB of keys
  std::deque<std::pair<std::uint64_t, std::vector<Eigen::Vector3i>>> voxels_;
  size_t kept_voxels_ = 0;
  std::uint64_t count_ = 0;
  std::deque<std::pair<std::uint64_t, Eigen::AlignedBox3d>> boxes_;
  Eigen::AlignedBox3d known_;
};

}  // namespace qnav

#pragma once
// The bookkeeping behind OccupancyMap::update_count() and changed_region(): the box each
// integration touched, for the last few hundred integrations.
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <utility>

namespace qnav {

class UpdateHistory {
 public:
  void clear() {
    count_ = 0;
    boxes_.clear();
    known_.setEmpty();
  }
  void record(const Eigen::AlignedBox3d& box) {
    ++count_;
    known_.extend(box);
    boxes_.emplace_back(count_, box);
    if (boxes_.size() > kKept) boxes_.pop_front();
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
  std::uint64_t count_ = 0;
  std::deque<std::pair<std::uint64_t, Eigen::AlignedBox3d>> boxes_;
  Eigen::AlignedBox3d known_;
};

}  // namespace qnav

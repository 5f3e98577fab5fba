#include <algorithm>
#include <cmath>

#include "qnav/exploration/frontier.hpp"
#include "qnav/mapping/voxel_traversal.hpp"

namespace qnav::exploration {

void FrontierVoxels::reset() {
  cells_.clear();
  seen_ = 0;
}

Eigen::AlignedBox3d FrontierVoxels::update(const OccupancyMap& map) {
  const double res = map.resolution();
  Eigen::AlignedBox3d region = map.changed_region(seen_);
  seen_ = map.update_count();
  if (region.isEmpty()) return region;
  // A voxel's frontier status depends on its 6-neighbours: look one voxel beyond the region.
  const Eigen::Vector3i lo = voxel_key(region.min(), res) - Eigen::Vector3i::Ones();
  const Eigen::Vector3i hi = voxel_key(region.max(), res) + Eigen::Vector3i::Ones();
  const int zlo = std::max(lo.z(), static_cast<int>(std::floor(min_z_ / res)));
  const int zhi = std::min(hi.z(), static_cast<int>(std::floor(max_z_ / res)));
  static const Eigen::Vector3i n6[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int z = zlo; z <= zhi; ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const Eigen::Vector3i k(x, y, z);
        bool frontier = false;
        if (map.state(voxel_center(k, res)) == VoxelState::free)
          for (const auto& d : n6)
            if (map.state(voxel_center(k + d, res)) == VoxelState::unknown) {
              frontier = true;
              break;
            }
        if (frontier) cells_.insert(k);
        else cells_.erase(k);
      }
  return Eigen::AlignedBox3d(voxel_center(Eigen::Vector3i(lo.x(), lo.y(), zlo), res),
                             voxel_center(Eigen::Vector3i(hi.x(), hi.y(), zhi), res));
}

void FrontierTracker::reset() {
  voxels_.reset();
  clusters_.clear();
  next_id_ = 1;
}

std::vector<std::uint64_t> FrontierTracker::update(const OccupancyMap& map) {
  const double res = map.resolution();
  const Eigen::AlignedBox3d examined = voxels_.update(map);
  std::vector<std::uint64_t> created;
  if (examined.isEmpty()) return created;
  // Clusters the examined region reaches (within the clustering tolerance) are dissolved.
  Eigen::AlignedBox3d reach = examined;
  reach.min().array() -= options_.tolerance + res;
  reach.max().array() += options_.tolerance + res;
  std::vector<Eigen::Vector3i> pool;
  for (auto it = clusters_.begin(); it != clusters_.end();) {
    if (it->second.box.intersects(reach)) {
      for (const auto& k : it->second.cells)
        if (voxels_.contains(k)) pool.push_back(k);
      it = clusters_.erase(it);
    } else {
      ++it;
    }
  }
  // ... and re-clustered with every frontier cell of the region.
  const Eigen::Vector3i lo = voxel_key(reach.min(), res), hi = voxel_key(reach.max(), res);
  for (const auto& k : voxels_.cells())
    if ((k.array() >= lo.array()).all() && (k.array() <= hi.array()).all()) pool.push_back(k);
  std::sort(pool.begin(), pool.end(), [](const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  pool.erase(std::unique(pool.begin(), pool.end()), pool.end());
  for (auto& c : cluster_frontier(std::move(pool), res, options_)) {
    c.id = next_id_++;
    created.push_back(c.id);
    clusters_.emplace(c.id, std::move(c));
  }
  return created;
}

}  // namespace qnav::exploration

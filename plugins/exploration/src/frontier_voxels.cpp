#include <algorithm>
#include <cmath>
#include <map>

#include "qnav/exploration/frontier.hpp"
#include "qnav/mapping/voxel_traversal.hpp"

namespace qnav::exploration {

void FrontierVoxels::reset() {
  cells_.clear();
  seen_ = 0;
}

namespace {
struct KeyVectorLess {
  bool operator()(const std::vector<Eigen::Vector3i>& a, const std::vector<Eigen::Vector3i>& b) const {
    return std::lexicographical_compare(a.begin(), a.end(), b.begin(), b.end(), [](const Eigen::Vector3i& x, const Eigen::Vector3i& y) {
      return std::lexicographical_compare(x.data(), x.data() + 3, y.data(), y.data() + 3);
    });
  }
};
const Eigen::Vector3i kN6[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
}  // namespace

void FrontierVoxels::examine(const OccupancyMap& map, const Eigen::Vector3i& k, double res) {
  bool frontier = false;
  (void)res;
  if (map.voxel_state(k) == VoxelState::free)
    for (const auto& d : kN6)
      if (map.voxel_state(k + d) == VoxelState::unknown) {
        frontier = true;
        break;
      }
  if (frontier) cells_.insert(k);
  else cells_.erase(k);
}

Eigen::AlignedBox3d FrontierVoxels::update(const OccupancyMap& map) {
  const double res = map.resolution();
  const std::uint64_t since = seen_;
  seen_ = map.update_count();
  const int zlo = static_cast<int>(std::floor(min_z_ / res)), zhi = static_cast<int>(std::floor(max_z_ / res));
  // Preferred: only the voxels whose state changed, and their 6-neighbours (whose frontier
  // status depends on them).
  changed_.clear();
  if (map.changed_voxels(since, changed_)) {
    Eigen::AlignedBox3d box;
    box.setEmpty();
    to_examine_.clear();
    for (const auto& k : changed_) {
      to_examine_.push_back(k);
      for (const auto& d : kN6) to_examine_.push_back(k + d);
    }
    // Examining a voxel twice gives the same answer: no need to deduplicate.
    for (const auto& k : to_examine_) {
      if (k.z() < zlo || k.z() > zhi) continue;
      examine(map, k, res);
      box.extend(voxel_center(k, res));
    }
    return box;
  }
  // Otherwise every voxel of the changed region, one voxel beyond it.
  Eigen::AlignedBox3d region = map.changed_region(since);
  if (region.isEmpty()) return region;
  const Eigen::Vector3i lo = voxel_key(region.min(), res) - Eigen::Vector3i::Ones();
  const Eigen::Vector3i hi = voxel_key(region.max(), res) + Eigen::Vector3i::Ones();
  for (int z = std::max(lo.z(), zlo); z <= std::min(hi.z(), zhi); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) examine(map, Eigen::Vector3i(x, y, z), res);
  return Eigen::AlignedBox3d(voxel_center(Eigen::Vector3i(lo.x(), lo.y(), std::max(lo.z(), zlo)), res),
                             voxel_center(Eigen::Vector3i(hi.x(), hi.y(), std::min(hi.z(), zhi)), res));
}

void FrontierTracker::reset() {
  voxels_.reset();
  clusters_.clear();
  next_id_ = 1;
  next_component_ = 1;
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
  // Touched clusters are dissolved. A part of a large component (a PCA split) may leave a
  // fragment smaller than min_size: it still belongs to a large frontier, so cells inherited
  // from such parts are kept whatever the size of the cluster they end up in.
  std::map<std::uint64_t, size_t> component_size;
  for (const auto& [id, c] : clusters_) component_size[c.component] += c.cells.size();
  std::vector<Eigen::Vector3i> pool;
  KeySet inherited;
  std::map<std::vector<Eigen::Vector3i>, std::uint64_t, KeyVectorLess> dissolved;  // cells -> old id
  for (auto it = clusters_.begin(); it != clusters_.end();) {
    if (it->second.box.intersects(reach)) {
      const bool large = component_size[it->second.component] >= static_cast<size_t>(options_.min_size);
      for (const auto& k : it->second.cells)
        if (voxels_.contains(k)) {
          pool.push_back(k);
          if (large) inherited.insert(k);
        }
      dissolved.emplace(it->second.cells, it->first);
      it = clusters_.erase(it);
    } else {
      ++it;
    }
  }
  // ... and re-clustered with every frontier cell of the region.
  for (const auto& k : voxels_.cells())
    if (reach.contains(voxel_center(k, res))) pool.push_back(k);
  std::sort(pool.begin(), pool.end(), [](const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  pool.erase(std::unique(pool.begin(), pool.end()), pool.end());
  std::map<std::uint64_t, std::uint64_t> component_ids;  // this clustering's -> the tracker's
  ClusteringOptions all = options_;
  all.min_size = 1;  // min_size is applied below, where inherited cells are known
  for (auto& c : cluster_frontier(std::move(pool), res, all)) {
    if (static_cast<int>(c.cells.size()) < options_.min_size &&
        std::none_of(c.cells.begin(), c.cells.end(), [&](const Eigen::Vector3i& k) { return inherited.count(k) > 0; }))
      continue;
    auto [slot, fresh] = component_ids.emplace(c.component, 0);
    if (fresh) slot->second = next_component_++;
    c.component = slot->second;
    // A cluster that came out with exactly the cells it had keeps its id (and what generators
    // cached for it): only clusters whose cells changed count as created.
    auto same = dissolved.find(c.cells);
    if (same != dissolved.end()) {
      c.id = same->second;
    } else {
      c.id = next_id_++;
      created.push_back(c.id);
    }
    clusters_.emplace(c.id, std::move(c));
  }
  return created;
}

}  // namespace qnav::exploration

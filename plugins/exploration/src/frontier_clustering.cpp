// The one translation unit of the exploration library that includes PCL.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <array>
#include <limits>
#include <map>

#include "qnav/exploration/frontier.hpp"
#include "qnav/mapping/voxel_traversal.hpp"

namespace qnav::exploration {

namespace {

// A neighbour search for PCL's Euclidean clustering that exploits what frontier clouds are:
// voxel centres. A dense index over the cloud's bounding box answers a radius query with the
// few voxel offsets inside the radius, instead of a k-d tree descent (about 30x faster on
// frontier clouds; same neighbours, so the same clusters).
class VoxelNeighbourSearch final : public pcl::search::Search<pcl::PointXYZ> {
 public:
  explicit VoxelNeighbourSearch(double res) : pcl::search::Search<pcl::PointXYZ>("VoxelNeighbourSearch", false), res_(res) {}

  void setInputCloud(const PointCloudConstPtr& cloud, const IndicesConstPtr& indices = IndicesConstPtr()) override {
    input_ = cloud;
    indices_ = indices;
    lo_ = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
    Eigen::Vector3i hi = Eigen::Vector3i::Constant(std::numeric_limits<int>::min());
    keys_.clear();
    for (const auto& p : cloud->points) {
      keys_.push_back(key(p));
      lo_ = lo_.cwiseMin(keys_.back());
      hi = hi.cwiseMax(keys_.back());
    }
    dims_ = keys_.empty() ? Eigen::Vector3i::Zero() : Eigen::Vector3i((hi - lo_).array() + 1);
    index_.assign(keys_.empty() ? 0 : static_cast<size_t>(dims_.x()) * dims_.y() * dims_.z(), -1);
    for (size_t i = 0; i < keys_.size(); ++i) index_[slot(keys_[i] - lo_)] = static_cast<int>(i);
  }

  int radiusSearch(const pcl::PointXYZ& point, double radius, pcl::Indices& k_indices, std::vector<float>& k_sqr_distances,
                   unsigned int max_nn = 0) const override {
    k_indices.clear();
    k_sqr_distances.clear();
    const int n = static_cast<int>(std::ceil(radius / res_));
    const Eigen::Vector3i c = key(point);
    const Eigen::Vector3f q = point.getVector3fMap();
    for (int dz = -n; dz <= n; ++dz)
      for (int dy = -n; dy <= n; ++dy)
        for (int dx = -n; dx <= n; ++dx) {
          const Eigen::Vector3i l = c + Eigen::Vector3i(dx, dy, dz) - lo_;
          if ((l.array() < 0).any() || (l.array() >= dims_.array()).any()) continue;
          const int i = index_[slot(l)];
          if (i < 0) continue;
          const float d2 = ((*input_)[static_cast<size_t>(i)].getVector3fMap() - q).squaredNorm();
          if (d2 > radius * radius) continue;
          k_indices.push_back(i);
          k_sqr_distances.push_back(d2);
          if (max_nn && k_indices.size() >= max_nn) return static_cast<int>(k_indices.size());
        }
    return static_cast<int>(k_indices.size());
  }

  // Not used by the clustering; a plain scan, correct for any query.
  int nearestKSearch(const pcl::PointXYZ& point, int k, pcl::Indices& k_indices,
                     std::vector<float>& k_sqr_distances) const override {
    std::vector<std::pair<float, int>> all;
    for (size_t i = 0; i < input_->size(); ++i)
      all.emplace_back(((*input_)[i].getVector3fMap() - point.getVector3fMap()).squaredNorm(), static_cast<int>(i));
    const size_t m = std::min(all.size(), static_cast<size_t>(std::max(k, 0)));
    std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(m), all.end());
    k_indices.resize(m);
    k_sqr_distances.resize(m);
    for (size_t i = 0; i < m; ++i) {
      k_indices[i] = all[i].second;
      k_sqr_distances[i] = all[i].first;
    }
    return static_cast<int>(m);
  }

 private:
  Eigen::Vector3i key(const pcl::PointXYZ& p) const {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x / res_)), static_cast<int>(std::floor(p.y / res_)),
                           static_cast<int>(std::floor(p.z / res_)));
  }
  size_t slot(const Eigen::Vector3i& l) const { return (static_cast<size_t>(l.z()) * dims_.y() + l.y()) * dims_.x() + l.x(); }
  double res_;
  std::vector<Eigen::Vector3i> keys_;
  Eigen::Vector3i lo_ = Eigen::Vector3i::Zero(), dims_ = Eigen::Vector3i::Zero();
  std::vector<int> index_;
};

bool key_less(const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
  return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
}

// FUEL's split: while some cell lies farther than max_extent from the mean, cut the cluster
// by the plane through the mean normal to its first principal axis.
void split_by_pca(std::vector<Eigen::Vector3i> cells, double res, double max_extent, int depth,
                  std::vector<std::vector<Eigen::Vector3i>>& out) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& k : cells) mean += voxel_center(k, res);
  mean /= static_cast<double>(cells.size());
  double far = 0.0;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& k : cells) {
    const Eigen::Vector3d d = voxel_center(k, res) - mean;
    far = std::max(far, d.norm());
    cov += d * d.transpose();
  }
  if (far <= max_extent || cells.size() < 2 || depth > 32) {
    out.push_back(std::move(cells));
    return;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d axis = eig.eigenvectors().col(2);  // largest eigenvalue last
  std::vector<Eigen::Vector3i> a, b;
  for (const auto& k : cells) ((voxel_center(k, res) - mean).dot(axis) >= 0 ? a : b).push_back(k);
  if (a.empty() || b.empty()) {
    out.push_back(std::move(cells));
    return;
  }
  split_by_pca(std::move(a), res, max_extent, depth + 1, out);
  split_by_pca(std::move(b), res, max_extent, depth + 1, out);
}

FrontierCluster finish(std::vector<Eigen::Vector3i> cells, double res, double sample_cell) {
  std::sort(cells.begin(), cells.end(), key_less);
  FrontierCluster c;
  c.box.setEmpty();
  for (const auto& k : cells) {
    const Eigen::Vector3d p = voxel_center(k, res);
    c.centroid += p;
    c.box.extend(p);
  }
  c.centroid /= static_cast<double>(cells.size());
  // Down-sampling: per coarse cell, the frontier voxel nearest to the mean of its voxels (a
  // real frontier voxel, so a viewpoint that sees the sample sees frontier).
  std::map<std::array<int, 3>, std::pair<Eigen::Vector3d, std::vector<Eigen::Vector3d>>> bins;
  for (const auto& k : cells) {
    const Eigen::Vector3d p = voxel_center(k, res);
    const Eigen::Vector3i b = voxel_key(p, std::max(sample_cell, res));
    // Eigen vectors are not zero-initialised: a new bin starts from an explicit zero sum.
    auto [slot, fresh] = bins.try_emplace({b.x(), b.y(), b.z()});
    auto& bin = slot->second;
    if (fresh) bin.first.setZero();
    bin.first += p;
    bin.second.push_back(p);
  }
  for (auto& [key, bin] : bins) {
    const Eigen::Vector3d mean = bin.first / static_cast<double>(bin.second.size());
    const auto best = std::min_element(bin.second.begin(), bin.second.end(), [&](const auto& x, const auto& y) {
      return (x - mean).squaredNorm() < (y - mean).squaredNorm();
    });
    c.samples.push_back(*best);
  }
  c.cells = std::move(cells);
  return c;
}

}  // namespace

std::vector<FrontierCluster> cluster_frontier(std::vector<Eigen::Vector3i> cells, double res,
                                              const ClusteringOptions& options) {
  std::vector<FrontierCluster> out;
  if (cells.empty()) return out;
  std::sort(cells.begin(), cells.end(), key_less);
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(cells.size());
  for (const auto& k : cells) {
    const Eigen::Vector3d p = voxel_center(k, res);
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  }
  // A dense voxel index as PCL's search method, unless the cloud's box is too big for one.
  Eigen::Vector3i lo = cells.front(), hi = cells.front();
  for (const auto& k : cells) {
    lo = lo.cwiseMin(k);
    hi = hi.cwiseMax(k);
  }
  const double box_cells = static_cast<double>(hi.x() - lo.x() + 1) * (hi.y() - lo.y() + 1) * (hi.z() - lo.z() + 1);
  pcl::search::Search<pcl::PointXYZ>::Ptr tree;
  if (box_cells <= 2e7) tree.reset(new VoxelNeighbourSearch(res));
  else tree.reset(new pcl::search::KdTree<pcl::PointXYZ>(false));
  std::vector<pcl::PointIndices> groups;
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(options.tolerance);
  ec.setMinClusterSize(std::max(1, options.min_size));
  ec.setMaxClusterSize(std::numeric_limits<int>::max());
  ec.setSearchMethod(tree);
  ec.setInputCloud(cloud);
  ec.extract(groups);
  // Components numbered by their smallest cell, so the numbering does not follow PCL's order.
  std::vector<std::vector<Eigen::Vector3i>> members(groups.size());
  for (size_t g = 0; g < groups.size(); ++g) {
    for (int i : groups[g].indices) members[g].push_back(cells[static_cast<size_t>(i)]);
    std::sort(members[g].begin(), members[g].end(), key_less);
  }
  std::sort(members.begin(), members.end(), [](const auto& a, const auto& b) { return key_less(a.front(), b.front()); });
  for (size_t g = 0; g < members.size(); ++g) {
    std::vector<std::vector<Eigen::Vector3i>> parts;
    split_by_pca(std::move(members[g]), res, options.max_extent, 0, parts);
    for (auto& p : parts) {
      out.push_back(finish(std::move(p), res, options.sample_cell));
      out.back().component = g;
    }
  }
  // The order of PCL's groups follows its seeds; sort by the smallest cell for determinism.
  std::sort(out.begin(), out.end(),
            [](const FrontierCluster& a, const FrontierCluster& b) { return key_less(a.cells.front(), b.cells.front()); });
  return out;
}

}  // namespace qnav::exploration

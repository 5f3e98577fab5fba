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
    auto& bin = bins[{b.x(), b.y(), b.z()}];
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
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(cloud);
  std::vector<pcl::PointIndices> groups;
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(options.tolerance);
  ec.setMinClusterSize(std::max(1, options.min_size));
  ec.setMaxClusterSize(std::numeric_limits<int>::max());
  ec.setSearchMethod(tree);
  ec.setInputCloud(cloud);
  ec.extract(groups);
  std::vector<std::vector<Eigen::Vector3i>> parts;
  for (const auto& g : groups) {
    std::vector<Eigen::Vector3i> members;
    members.reserve(g.indices.size());
    for (int i : g.indices) members.push_back(cells[static_cast<size_t>(i)]);
    split_by_pca(std::move(members), res, options.max_extent, 0, parts);
  }
  for (auto& p : parts) out.push_back(finish(std::move(p), res, options.sample_cell));
  // The order of PCL's groups follows its seeds; sort by the smallest cell for determinism.
  std::sort(out.begin(), out.end(),
            [](const FrontierCluster& a, const FrontierCluster& b) { return key_less(a.cells.front(), b.cells.front()); });
  return out;
}

}  // namespace qnav::exploration

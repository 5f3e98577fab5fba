// Frontiers on hand-built maps: voxels, cluster counts, tiny clusters dropped, the PCA split
// of a long cluster, frontiers above the drone, and the incremental update keeping untouched
// clusters.
#include <gtest/gtest.h>

#include <array>
#include <set>

#include "qnav/exploration/frontier.hpp"
#include "test_grid.hpp"

namespace qnav::exploration {
namespace {

using qnav::test::TestGrid;
using V = Eigen::Vector3d;

TEST(FrontierVoxels, AreKnownFreeVoxelsWithAnUnknownSixNeighbour) {
  TestGrid map;
  map.set(V(0, 0, 0), V(1, 1, 1), VoxelState::free);  // a 10x10x10 free cube in unknown space
  FrontierVoxels f(-10, 10);
  f.update(map);
  // Its boundary shell: 10^3 - 8^3 voxels.
  EXPECT_EQ(f.cells().size(), 1000u - 512u);
  EXPECT_TRUE(f.contains(Eigen::Vector3i(0, 5, 5)));
  EXPECT_FALSE(f.contains(Eigen::Vector3i(5, 5, 5)));
  // Walls on two sides: those faces are no longer frontier.
  map.set(V(-0.1, -0.1, -0.1), V(-0.01, 1.1, 1.1), VoxelState::occupied);
  f.update(map);
  EXPECT_FALSE(f.contains(Eigen::Vector3i(0, 5, 5)));
  EXPECT_TRUE(f.contains(Eigen::Vector3i(9, 5, 5)));
}

TEST(FrontierClusters, CountsSeparateRegionsAndDropsTinyOnes) {
  TestGrid map;
  map.set(V(0, 0, 1), V(1, 1, 2), VoxelState::free);
  map.set(V(3, 0, 1), V(4, 1, 2), VoxelState::free);
  map.set(V(6, 0, 1.5), V(6.05, 0.05, 1.55), VoxelState::free);  // one voxel: a tiny cluster
  FrontierTracker t(-10, 10, ClusteringOptions{});
  t.update(map);
  ASSERT_EQ(t.clusters().size(), 2u);
  for (const auto& [id, c] : t.clusters()) {
    EXPECT_EQ(c.cells.size(), 1000u - 512u);
    EXPECT_FALSE(c.samples.empty());
    EXPECT_LT(c.samples.size(), c.cells.size());  // down-sampled
    EXPECT_NEAR(c.centroid.y(), 0.5, 0.06);
  }
}

TEST(FrontierClusters, ALongClusterIsSplitUntilEachFitsTheExtent) {
  TestGrid map;
  map.set(V(0, 0, 1), V(10, 0.5, 1.5), VoxelState::free);  // a 10 m corridor
  ClusteringOptions o;
  o.max_extent = 2.0;
  FrontierTracker t(-10, 10, o);
  t.update(map);
  EXPECT_EQ(t.clusters().size(), 4u);  // halved twice: 2.5 m pieces
  size_t cells = 0;
  for (const auto& [id, c] : t.clusters()) {
    cells += c.cells.size();
    for (const auto& k : c.cells) EXPECT_LE((voxel_center(k, 0.1) - c.centroid).norm(), o.max_extent + 1e-9);
  }
  EXPECT_EQ(cells, t.voxels().cells().size());  // split, not dropped
}

TEST(FrontierClusters, FrontiersAboveTheDroneCount) {
  TestGrid map;
  map.set(V(0, 0, 0), V(2, 2, 0.05), VoxelState::occupied);  // floor
  map.set(V(0, 0, 0.1), V(2, 2, 3.0), VoxelState::free);     // open upwards: unknown above 3 m
  map.set(V(-0.1, -0.1, 0), V(2.1, -0.05, 3.0), VoxelState::occupied);
  map.set(V(-0.1, 2.05, 0), V(2.1, 2.1, 3.0), VoxelState::occupied);
  map.set(V(-0.1, 0, 0), V(-0.05, 2.0, 3.0), VoxelState::occupied);
  map.set(V(2.05, 0, 0), V(2.1, 2.0, 3.0), VoxelState::occupied);
  FrontierTracker t(0.0, 4.0, ClusteringOptions{});
  t.update(map);
  // Walls and floor are known: the only frontier is the layer under the unknown space above.
  ASSERT_EQ(t.clusters().size(), 1u);
  const FrontierCluster& c = t.clusters().begin()->second;
  EXPECT_EQ(c.cells.size(), 400u);
  EXPECT_NEAR(c.centroid.z(), 2.95, 1e-9);
}

TEST(FrontierTracker, KeepsClustersTheUpdateDoesNotReach) {
  TestGrid map;
  map.set(V(0, 0, 1), V(1, 1, 2), VoxelState::free);
  map.set(V(5, 0, 1), V(6, 1, 2), VoxelState::free);
  FrontierTracker t(-10, 10, ClusteringOptions{});
  t.update(map);
  ASSERT_EQ(t.clusters().size(), 2u);
  const std::uint64_t far_id = t.clusters().rbegin()->first;
  // Explore around the first cube only.
  map.set(V(-1, -1, 0.5), V(2, 2, 2.5), VoxelState::free);
  const auto created = t.update(map);
  EXPECT_EQ(t.clusters().count(far_id), 1u);  // untouched
  EXPECT_FALSE(created.empty());
  for (auto id : created) EXPECT_NE(id, far_id);
  for (auto id : created) EXPECT_LT(t.clusters().at(id).centroid.x(), 3.0);
}

TEST(FrontierTracker, KeepsFragmentsOfLargeFrontiersAndNeverSharesACell) {
  TestGrid map;
  map.set(V(0, 0, 1), V(10, 0.5, 1.5), VoxelState::free);  // a corridor: split into four parts
  ClusteringOptions o;
  o.min_size = 30;
  FrontierTracker t(-10, 10, o);
  t.update(map);
  ASSERT_EQ(t.clusters().size(), 4u);
  // Observe a little of one part: walls over 0.6 m of its side.
  map.set(V(1.0, -0.1, 1.0), V(1.6, -0.01, 1.5), VoxelState::occupied);
  t.update(map);
  std::set<std::array<int, 3>> seen;
  size_t in_clusters = 0;
  for (const auto& [id, c] : t.clusters())
    for (const auto& k : c.cells) {
      EXPECT_TRUE(seen.insert({k.x(), k.y(), k.z()}).second) << "a cell in two clusters";
      EXPECT_TRUE(t.voxels().contains(k));
      ++in_clusters;
    }
  // Nothing of the long frontier was dropped for being a small leftover of one part.
  EXPECT_EQ(in_clusters, t.voxels().cells().size());
}

TEST(FrontierClusters, DoNotDependOnTheOrderOfCells) {
  std::vector<Eigen::Vector3i> cells;
  for (int x = 0; x < 40; ++x)
    for (int y = 0; y < 5; ++y) cells.emplace_back(x, y, 10);
  auto a = cluster_frontier(cells, 0.1, ClusteringOptions{});
  std::reverse(cells.begin(), cells.end());
  auto b = cluster_frontier(cells, 0.1, ClusteringOptions{});
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].cells, b[i].cells);
}

}  // namespace
}  // namespace qnav::exploration

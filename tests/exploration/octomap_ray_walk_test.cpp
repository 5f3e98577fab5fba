// The octomap plugin's ray walk (plugins/octomap_map/ray_walk.hpp) against OctoMap's own
// OcTree::computeRayKeys: the same keys in the same order, and the same refusals, for rays in
// every direction, along the axes and the diagonals, from origins on and beside voxel borders,
// to voxel centres (what the plugin casts to) and to arbitrary points.
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <random>
#include <vector>

#include "ray_walk.hpp"

namespace qnav {
namespace {

std::vector<octomap::OcTreeKey> walked(const octomap::OcTree& tree, const octomap::point3d& o, const octomap::point3d& e,
                                       bool* ok) {
  std::vector<octomap::OcTreeKey> keys;
  octomap::OcTreeKey ko;
  if (!tree.coordToKeyChecked(o, ko)) {
    *ok = false;
    return keys;
  }
  // The axis and step given with each key lead from the key before to it.
  *ok = octomap_ray::walk_ray(tree, o, ko, e, [&](const octomap::OcTreeKey& k, int axis, int step) {
    if (keys.empty()) {
      EXPECT_EQ(axis, -1);
      EXPECT_EQ(step, 0);
    } else {
      ASSERT_TRUE(axis >= 0 && axis < 3 && (step == 1 || step == -1)) << axis << " " << step;
      octomap::OcTreeKey from = keys.back();
      from[axis] = static_cast<octomap::key_type>(from[axis] + step);
      EXPECT_TRUE(from == k) << "axis " << axis << " step " << step;
    }
    keys.push_back(k);
  });
  if (!*ok) keys.clear();
  return keys;
}

// Compares one ray; returns the number of keys (so the caller can check rays were long).
size_t expect_same_ray(const octomap::OcTree& tree, const octomap::point3d& o, const octomap::point3d& e) {
  octomap::KeyRay ray;
  const bool stock_ok = tree.computeRayKeys(o, e, ray);
  bool ok = false;
  const std::vector<octomap::OcTreeKey> keys = walked(tree, o, e, &ok);
  EXPECT_EQ(ok, stock_ok) << o << " -> " << e;
  if (!stock_ok) return 0;
  const std::vector<octomap::OcTreeKey> stock(ray.begin(), ray.end());
  EXPECT_EQ(keys.size(), stock.size()) << o << " -> " << e;
  for (size_t i = 0; i < std::min(keys.size(), stock.size()); ++i)
    if (!(keys[i] == stock[i])) {
      ADD_FAILURE() << o << " -> " << e << ": key " << i << " differs";
      break;
    }
  return stock.size();
}

TEST(MapBackends, OctomapRayWalkGivesComputeRayKeysKeys) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> coord(-12.0f, 12.0f), unit(0.0f, 1.0f);
  std::uniform_int_distribution<int> offset(-60, 60), small(-3, 3);
  for (double res : {0.1, 0.05, 0.2}) {
    octomap::OcTree tree(res);
    size_t keys = 0, rays = 0;
    for (int i = 0; i < 6000; ++i) {
      octomap::point3d o(coord(rng), coord(rng), coord(rng));
      // Every fourth origin on a voxel border (or a float away from one), where ties are decided.
      if (i % 4 == 1) o.x() = static_cast<float>(std::round(o.x() / res) * res);
      if (i % 4 == 2) o = tree.keyToCoord(tree.coordToKey(o));  // a voxel centre
      const octomap::OcTreeKey ko = tree.coordToKey(o);
      octomap::OcTreeKey ke = ko;
      const int kind = i % 5;
      for (int a = 0; a < 3; ++a) ke[a] = static_cast<octomap::key_type>(ko[a] + (kind == 4 ? small(rng) : offset(rng)));
      if (kind == 1) ke[1] = ko[1], ke[2] = ko[2];  // along x
      if (kind == 2) {                              // a diagonal: equal offsets on two or three axes
        const int d = offset(rng);
        ke[0] = static_cast<octomap::key_type>(ko[0] + d);
        ke[1] = static_cast<octomap::key_type>(ko[1] - d);
        if (i % 2) ke[2] = static_cast<octomap::key_type>(ko[2] + d);
      }
      const octomap::point3d centre = tree.keyToCoord(ke);
      keys += expect_same_ray(tree, o, centre);
      // And to a point anywhere in that voxel.
      const octomap::point3d jitter(static_cast<float>((unit(rng) - 0.5) * res), static_cast<float>((unit(rng) - 0.5) * res),
                                    static_cast<float>((unit(rng) - 0.5) * res));
      keys += expect_same_ray(tree, o, centre + jitter);
      rays += 2;
    }
    // The end in the origin's voxel: no key; an end outside the tree: refused by both.
    const octomap::point3d o(1.23f, -4.56f, 0.78f);
    EXPECT_EQ(expect_same_ray(tree, o, o + octomap::point3d(static_cast<float>(res * 0.1), 0.0f, 0.0f)), 0u);
    expect_same_ray(tree, o, octomap::point3d(1e7f, 0.0f, 0.0f));
    EXPECT_GT(keys, rays * 20) << "the rays should cross many voxels at resolution " << res;
  }
}

}  // namespace
}  // namespace qnav

// The evaluator's look at the agent's map after a collision (qnav/evaluation/contact_map.hpp):
// the voxels whose boxes reach within the body radius of the contact, by state.
#include "qnav/evaluation/contact_map.hpp"

#include <gtest/gtest.h>

#include "exploration/test_grid.hpp"
#include "qnav/mapping/voxel_traversal.hpp"

namespace qnav {
namespace {

TEST(ContactMap, CountsTheVoxelsInReachByState) {
  test::TestGrid g(0.1);
  const Eigen::Vector3d c = voxel_center(Eigen::Vector3i(10, 10, 10), 0.1);
  g.set(c - Eigen::Vector3d::Constant(0.6), c + Eigen::Vector3d::Constant(0.6), VoxelState::free);
  // One occupied voxel whose face is 0.15 m away, one unknown one 0.25 m away (out of reach).
  g.set(c + Eigen::Vector3d(0.2, 0, 0), c + Eigen::Vector3d(0.2, 0, 0), VoxelState::occupied);
  g.set(c + Eigen::Vector3d(0, 0.3, 0), c + Eigen::Vector3d(0, 0.3, 0), VoxelState::unknown);
  const ContactMap m = map_at_contact(g, c, 0.2);
  EXPECT_EQ(m.occupied, 1);
  EXPECT_EQ(m.unknown, 0);
  EXPECT_GT(m.free, 30);
  const ContactMap wider = map_at_contact(g, c, 0.26);
  EXPECT_EQ(wider.occupied, 1);
  EXPECT_EQ(wider.unknown, 1);
  EXPECT_GT(wider.free, m.free);
  EXPECT_EQ(describe(m), "the map within the body radius of the contact: 1 occupied, 0 unknown, " +
                             std::to_string(m.free) + " free voxels");
  // Outside what the map has seen everything is unknown.
  EXPECT_EQ(map_at_contact(g, c + Eigen::Vector3d(5, 5, 5), 0.2).free, 0);
}

}  // namespace
}  // namespace qnav

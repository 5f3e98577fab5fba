// The node generators on hand-built maps: exploration viewpoints (Eq. 3), cluster centroids,
// object-inspection viewpoints (Eq. 4), and the plugins' parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "qnav/config/config.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/exploration/frontier_centroids.hpp"
#include "qnav/exploration/frontier_viewpoints.hpp"
#include "qnav/exploration/object_viewpoints.hpp"
#include "qnav/exploration/plugin_params.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/node_generator.hpp"
#include "qnav/stages/selection_policy.hpp"
#include "test_grid.hpp"

namespace qnav::exploration {
namespace {

using qnav::test::TestGrid;
using V = Eigen::Vector3d;

// A 8 x 4 x 2.6 m room whose west half (x < 4) has been seen: free inside, walls, floor and
// ceiling known there; the east half is unknown.
void half_seen_room(TestGrid& map) {
  map.set(V(0, 0, 0), V(4, 4, 2.6), VoxelState::free);
  map.set(V(-0.1, -0.1, -0.1), V(4, 4.1, -0.01), VoxelState::occupied);  // floor
  map.set(V(-0.1, -0.1, 2.61), V(4, 4.1, 2.7), VoxelState::occupied);    // ceiling
  map.set(V(-0.1, -0.1, 0), V(-0.01, 4.1, 2.6), VoxelState::occupied);   // west wall
  map.set(V(0, -0.1, 0), V(4, -0.01, 2.6), VoxelState::occupied);        // south wall
  map.set(V(0, 4.01, 0), V(4, 4.1, 2.6), VoxelState::occupied);          // north wall
}

FrontierViewpointOptions viewpoint_options() {
  FrontierViewpointOptions o;
  o.gain_scale = GainScale::voxels;  // IG as unknown-voxel counts (the scales have their own test)
  o.path.radius = 0.3;
  o.path.min_z = 0.5;
  o.path.max_z = 2.0;
  return o;
}

TEST(FrontierViewpoints, PlacesScoredViewpointsInKnownFreeSpaceFacingTheFrontier) {
  TestGrid map;
  half_seen_room(map);
  FrontierViewpoints gen(viewpoint_options());
  const Pose pose = Pose::from_position_yaw(V(1.05, 2.05, 1.25), M_PI);  // looking west, away from the frontier
  const auto nodes = gen.generate(map, pose);
  ASSERT_FALSE(gen.tracker().clusters().empty());
  ASSERT_GE(nodes.size(), 2u);
  SafePathField check(viewpoint_options().path);
  const ActionNode* best = nullptr;
  for (const auto& n : nodes) {
    EXPECT_EQ(check.classify(map, n.viewpoint.position), CellClass::clear) << n.viewpoint.position.transpose();
    EXPECT_GE(n.information, viewpoint_options().min_gain);
    ASSERT_GE(n.path_length, 0.0);
    EXPECT_GE(n.path_length + 0.2, (n.viewpoint.position - pose.position).norm());
    // Eq. 3 with the paper's weights.
    const double dpsi = std::abs(std::remainder(n.viewpoint.yaw - pose.yaw(), 2 * M_PI));
    EXPECT_NEAR(n.viewpoint.score, 1.0 * n.information + 0.3 * dpsi - 0.1 * n.path_length, 1e-9);
    EXPECT_EQ(n.observation_node, 0);
    if (!best || n.viewpoint.score > best->viewpoint.score) best = &n;
  }
  // The best viewpoint looks east, into the unknown half.
  EXPECT_LT(std::abs(std::remainder(best->viewpoint.yaw, 2 * M_PI)), M_PI / 3 + 1e-9);
  EXPECT_GT(best->information, 200);
}

// viewpoints.utility: discounted. A subtracted λ_path·D costs every viewpoint the same per
// metre; the discount takes a share of its gain, so a far view must see e^(λ·ΔD) times more.
TEST(FrontierViewpoints, DiscountedUtilityTakesAShareOfTheGainPerMetre) {
  ViewpointWeights sum, discounted;
  discounted.discounted = true;
  discounted.lambda_discount = 0.1;
  // 30 frontier cells 10 m away against 20 cells 1 m away, no turn.
  EXPECT_GT(sum.exploration(30, 0, 10), sum.exploration(20, 0, 1));
  EXPECT_LT(discounted.exploration(30, 0, 10), discounted.exploration(20, 0, 1));
  EXPECT_NEAR(discounted.exploration(30, 0.5, 10), 30 * std::exp(-1.0) + 0.3 * 0.5, 1e-12);
  // The inspection score (Eq. 4) keeps its sum.
  EXPECT_DOUBLE_EQ(discounted.inspection(0.8, 0.5, 3), sum.inspection(0.8, 0.5, 3));
  // Every node of the generator is scored that way, and from the YAML.
  TestGrid map;
  half_seen_room(map);
  FrontierViewpointOptions o = viewpoint_options();
  o.weights = discounted;
  FrontierViewpoints gen(o);
  const Pose pose = Pose::from_position_yaw(V(1.05, 2.05, 1.25), M_PI);
  const auto nodes = gen.generate(map, pose);
  ASSERT_GE(nodes.size(), 2u);
  for (const auto& n : nodes) {
    const double dpsi = std::abs(std::remainder(n.viewpoint.yaw - pose.yaw(), 2 * M_PI));
    EXPECT_NEAR(n.viewpoint.score, n.information * std::exp(-0.1 * n.path_length) + 0.3 * dpsi, 1e-9);
  }
  const Settings s = Settings::from_config(
      Config::parse("viewpoints: {utility: discounted, lambda_discount: 0.25}\n", "inline.yaml"));
  EXPECT_TRUE(s.viewpoints.discounted);
  EXPECT_DOUBLE_EQ(s.viewpoints.lambda_discount, 0.25);
  const ViewpointWeights from_yaml = viewpoint_weights(s);  // what the plugins are built with
  EXPECT_TRUE(from_yaml.discounted);
  EXPECT_DOUBLE_EQ(from_yaml.lambda_discount, 0.25);
  EXPECT_FALSE(Settings::from_config(Config::parse("seed: 1\n", "inline.yaml")).viewpoints.discounted);
  try {
    Settings::from_config(Config::parse("viewpoints: {utility: product}\n", "inline.yaml"));
    FAIL() << "utility: product accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("viewpoints.utility"), std::string::npos) << e.what();
  }
}

TEST(FrontierViewpoints, GreedySelectionIsBoundedPerClusterAndDeterministic) {
  TestGrid map;
  half_seen_room(map);
  FrontierViewpointOptions o = viewpoint_options();
  o.max_per_cluster = 2;
  o.turn_in_place = false;
  FrontierViewpoints a(o), b(o);
  const Pose pose = Pose::from_position_yaw(V(1.05, 2.05, 1.25), 0.0);
  const auto na = a.generate(map, pose);
  const auto nb = b.generate(map, pose);
  ASSERT_EQ(na.size(), nb.size());
  std::map<int, int> per_cluster;
  for (size_t i = 0; i < na.size(); ++i) {
    EXPECT_EQ(na[i].viewpoint.position, nb[i].viewpoint.position);
    EXPECT_EQ(na[i].viewpoint.yaw, nb[i].viewpoint.yaw);
    ++per_cluster[na[i].cluster];
  }
  for (const auto& [c, n] : per_cluster) EXPECT_LE(n, 2);
  // Once the east half is seen too (a closed room), no exploration node is left.
  map.set(V(4, 0, 0), V(8, 4, 2.6), VoxelState::free);
  map.set(V(4, -0.1, -0.1), V(8.1, 4.1, -0.01), VoxelState::occupied);
  map.set(V(4, -0.1, 2.61), V(8.1, 4.1, 2.7), VoxelState::occupied);
  map.set(V(8.01, -0.1, 0), V(8.1, 4.1, 2.6), VoxelState::occupied);
  map.set(V(4, -0.1, 0), V(8, -0.01, 2.6), VoxelState::occupied);
  map.set(V(4, 4.01, 0), V(8, 4.1, 2.6), VoxelState::occupied);
  EXPECT_TRUE(a.generate(map, pose).empty());
  EXPECT_TRUE(a.tracker().clusters().empty());
}

TEST(FrontierViewpoints, GainScalesPutIGOnThePathScale) {
  TestGrid map;
  half_seen_room(map);
  const Pose pose = Pose::from_position_yaw(V(1.05, 2.05, 1.25), 0.0);
  FrontierViewpointOptions o = viewpoint_options();
  o.turn_in_place = false;
  o.gain_scale = GainScale::voxels;
  FrontierViewpoints voxels(o);
  const auto raw = voxels.generate(map, pose);
  o.gain_scale = GainScale::frustum;
  FrontierViewpoints frustum(o);
  const auto fr = frustum.generate(map, pose);
  o.gain_scale = GainScale::frontier_cells;
  FrontierViewpoints cells(o);
  const auto fc = cells.generate(map, pose);
  ASSERT_FALSE(raw.empty());
  size_t samples = 0;
  for (const auto& [id, c] : cells.tracker().clusters()) samples = std::max(samples, c.samples.size());
  for (const auto& n : fr) {
    EXPECT_GT(n.information, 0.0);
    EXPECT_LE(n.information, 1.0);
    const double dpsi = std::abs(std::remainder(n.viewpoint.yaw - pose.yaw(), 2 * M_PI));
    EXPECT_NEAR(n.viewpoint.score, n.information + 0.3 * dpsi - 0.1 * n.path_length, 1e-9);
  }
  for (const auto& n : fc) {
    EXPECT_GE(n.information, 1.0);  // a candidate covers some of its cluster's cells
    EXPECT_LE(n.information, static_cast<double>(samples));
    EXPECT_EQ(n.information, std::round(n.information));
  }
  // Raw counts are hundreds; the scaled ones are on the scale of metres of path (λ_path = 0.1).
  double raw_top = 0, fr_top = 0;
  for (const auto& n : raw) raw_top = std::max(raw_top, n.information);
  for (const auto& n : fr) fr_top = std::max(fr_top, n.information);
  EXPECT_GT(raw_top, 200);
  EXPECT_LT(fr_top, 1.0);
}

TEST(FrontierViewpoints, AViewAlreadyTakenIsNotOfferedAgain) {
  // The drone flies to a viewpoint and takes its view, but the map does not change (what its
  // IG counted was out of the sensor's reach): the same viewpoint must not come back, or a
  // policy that takes it flips between two such views for the rest of the episode.
  TestGrid map;
  half_seen_room(map);
  const Pose start = Pose::from_position_yaw(V(1.05, 2.05, 1.25), M_PI);
  auto offered = [](const std::vector<ActionNode>& nodes, const Viewpoint& v) {
    for (const auto& n : nodes)
      if ((n.viewpoint.position - v.position).norm() < 1e-9 && std::abs(std::remainder(n.viewpoint.yaw - v.yaw, 2 * M_PI)) < 1e-9)
        return true;
    return false;
  };
  for (const double radius : {0.1, 0.0}) {
    FrontierViewpointOptions o = viewpoint_options();
    o.looked_radius = radius;
    FrontierViewpoints gen(o);
    const auto first = gen.generate(map, start);
    const ActionNode* far = nullptr;  // a cluster viewpoint away from the start
    for (const auto& n : first)
      if (n.path_length > 1.0 && (!far || n.viewpoint.score > far->viewpoint.score)) far = &n;
    ASSERT_NE(far, nullptr);
    const Viewpoint taken = far->viewpoint;
    // Passing a little off it (0.25 m away, or 20 degrees turned) is not taking its view: the
    // memory is of views taken, not of places.
    gen.generate(map, Pose::from_position_yaw(taken.position + V(0, 0.25, 0), taken.yaw));
    gen.generate(map, Pose::from_position_yaw(taken.position, taken.yaw + 20 * M_PI / 180));
    EXPECT_TRUE(offered(gen.generate(map, start), taken)) << "looked_radius " << radius;
    gen.generate(map, Pose::from_position_yaw(taken.position, taken.yaw + 0.05));  // the view is taken
    const auto again = gen.generate(map, start);
    EXPECT_EQ(offered(again, taken), radius == 0.0) << "looked_radius " << radius;
    // Other viewpoints stay on offer.
    EXPECT_FALSE(again.empty());
  }
  // The turn in place: from the start looking west, the best other yaw is offered; once the
  // drone has turned there and back, it is not offered from here again.
  FrontierViewpoints gen(viewpoint_options());
  const auto nodes = gen.generate(map, start);
  const ActionNode* turn = nullptr;
  for (const auto& n : nodes)
    if (n.cluster < 0 && n.path_length == 0.0) turn = &n;
  ASSERT_NE(turn, nullptr);
  const Viewpoint turned = turn->viewpoint;
  gen.generate(map, Pose::from_position_yaw(start.position, turned.yaw));
  const auto back = gen.generate(map, start);
  for (const auto& n : back) {
    if (n.cluster < 0 && n.path_length == 0.0) {
      EXPECT_GT(std::abs(std::remainder(n.viewpoint.yaw - turned.yaw, 2 * M_PI)), viewpoint_options().looked_yaw);
    }
  }
}

TEST(FrontierViewpoints, AClusterLookedAtFromMaxViewsDecisionsIsGivenUp) {
  // The drone looks at one frontier cluster from 1.5 m, three decisions in a row, and the map
  // does not change (what is unknown beside it cannot be seen): with max_views 3 that cluster
  // is given up, the others stay; with 0 (never) it stays on offer.
  TestGrid map;
  half_seen_room(map);
  const Pose start = Pose::from_position_yaw(V(1.05, 2.05, 1.25), M_PI);
  auto clusters_offered = [](const std::vector<ActionNode>& nodes) {
    std::set<int> ids;
    for (const auto& n : nodes)
      if (n.cluster >= 0) ids.insert(n.cluster);
    return ids;
  };
  for (const int max_views : {3, 0}) {
    FrontierViewpointOptions o = viewpoint_options();
    o.max_views = max_views;
    FrontierViewpoints gen(o);
    const std::set<int> all = clusters_offered(gen.generate(map, start));
    ASSERT_GE(all.size(), 2u);
    const int target = *all.begin();
    const V centroid = gen.tracker().clusters().at(static_cast<std::uint64_t>(target)).centroid;
    V at = centroid - V(1.5, 0, 0);
    at.z() = 1.25;
    const double yaw = std::atan2(centroid.y() - at.y(), centroid.x() - at.x());
    for (int k = 0; k < 2; ++k) {
      gen.generate(map, Pose::from_position_yaw(at + V(0, 0.05 * k, 0), yaw));
      EXPECT_TRUE(clusters_offered(gen.generate(map, start)).count(target)) << "after " << k + 1 << " views";
    }
    gen.generate(map, Pose::from_position_yaw(at + V(0, 0.1, 0), yaw));
    const std::set<int> left = clusters_offered(gen.generate(map, start));
    EXPECT_EQ(left.count(target), max_views == 0 ? 1u : 0u) << "max_views " << max_views;
    std::set<int> others = all;
    others.erase(target);
    for (int id : others) EXPECT_TRUE(left.count(id)) << "cluster " << id << ", max_views " << max_views;
  }
}

TEST(FrontierCentroids, GiveOneReachableNodePerCluster) {
  TestGrid map;
  half_seen_room(map);
  FrontierCentroidOptions o;
  o.path = viewpoint_options().path;
  FrontierCentroids gen(o);
  const Pose pose = Pose::from_position_yaw(V(1.05, 2.05, 1.25), 0.0);
  const auto nodes = gen.generate(map, pose);
  ASSERT_FALSE(nodes.empty());
  EXPECT_LE(nodes.size(), gen.tracker().clusters().size());
  SafePathField check(o.path);
  for (const auto& n : nodes) {
    EXPECT_EQ(check.classify(map, n.viewpoint.position), CellClass::clear);
    EXPECT_LE((n.viewpoint.position - gen.tracker().clusters().at(n.cluster).centroid).norm(),
              o.search_radius + 1.0);  // the centroid, moved into free space (and into the band)
    EXPECT_TRUE(std::isfinite(n.path_length));
  }
}

TEST(ObjectViewpoints, LookAtTheBoxFromOutsideItsMarginAndScoreByCoverage) {
  TestGrid map;
  map.set(V(0, 0, 0), V(6, 6, 2.6), VoxelState::free);
  const Eigen::AlignedBox3d box(V(2.8, 2.8, 0.8), V(3.4, 3.2, 1.4));  // a wall cabinet's size, free-floating
  map.set(box.min(), box.max(), VoxelState::occupied);
  ObjectViewpointOptions o;
  o.path = viewpoint_options().path;
  o.max_nodes = 4;
  ObjectViewpoints gen(o);
  const Pose pose = Pose::from_position_yaw(V(1.05, 1.05, 1.25), 0.0);
  EXPECT_TRUE(gen.generate(map, pose, {}).empty());
  SuspectedObject obj;
  obj.box = box;
  const auto nodes = gen.generate(map, pose, {obj});
  ASSERT_EQ(nodes.size(), 4u);
  for (size_t i = 0; i < nodes.size(); ++i) {
    const auto& n = nodes[i];
    EXPECT_EQ(n.kind, ActionNode::Kind::shortcut);
    const V p = n.viewpoint.position;
    EXPECT_GE((p - p.cwiseMax(box.min()).cwiseMin(box.max())).norm(), o.safety_margin - 1e-9);
    const V c = box.center();
    EXPECT_NEAR(n.viewpoint.yaw, std::atan2(c.y() - p.y(), c.x() - p.x()), 1e-9);
    EXPECT_GT(n.information, 0.0);
    EXPECT_LE(n.information, 1.0);
    if (i) {
      EXPECT_GE(nodes[i - 1].viewpoint.score, n.viewpoint.score);
    }
  }
  // From above the box one sees its top too: more of it than from its own level.
  const auto cands = gen.candidates(map, box);
  ASSERT_FALSE(cands.empty());
  double level = 0, above = 0;
  for (const auto& c : cands) {
    EXPECT_LE(c.coverage, 1.0);
    if (c.position.z() > 1.5) above = std::max(above, c.coverage);            // sees the top too
    if (std::abs(c.position.z() - 1.15) < 0.1) level = std::max(level, c.coverage);  // sides only
  }
  EXPECT_GT(above, level);
}

PluginRegistry& registry() {
  static PluginRegistry reg({QNAV_BUILD_PLUGIN_DIR});
  return reg;
}

TEST(ExplorationPlugins, AreCreatedFromConfigsAndCheckTheirBand) {
  const Settings settings;
  for (const char* type : {"frontier_viewpoints", "frontier_centroids", "object_viewpoints", "nearest_frontier"}) {
    StageConfig sc = StageConfig::of_type(type);
    sc.key_path = "pipeline.node_generators.x";
    auto gen = registry().create<NodeGenerator>(sc, settings);
    ASSERT_TRUE(gen) << type;
    // No map: nothing to generate, and no crash.
    NodeGenerationInput in;
    EXPECT_TRUE(gen->generate(in).empty()) << type;
    sc.node["min_height"] = 2.5;
    try {
      registry().create<NodeGenerator>(sc, settings);
      FAIL() << type << ": a band with min_height above max_height was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("pipeline.node_generators.x.min_height"), std::string::npos) << e.what();
    }
  }
}

TEST(FuelTourPolicy, ToursTheClustersPrefersShortcutsAndReportsItsPlan) {
  const Settings settings;
  StageConfig sc = StageConfig::of_type("fuel_tour");
  sc.key_path = "pipeline.selection_policy";
  auto policy = registry().create<SelectionPolicy>(sc, settings);
  TestGrid map;
  map.set(V(0, 0, 0), V(8, 4, 2.6), VoxelState::free);
  std::vector<ActionNode> nodes(3);
  const double xs[3] = {6.05, 2.05, 4.05};
  for (int i = 0; i < 3; ++i) {
    nodes[i].cluster = 10 + i;
    nodes[i].viewpoint.position = V(xs[i], 2.05, 1.25);
    nodes[i].information = 40;
    nodes[i].viewpoint.score = 10.0 * i;  // greedy would take the last one
  }
  SelectionInput in;
  in.nodes = &nodes;
  in.map = &map;
  in.pose = Pose::from_position_yaw(V(0.85, 2.05, 1.25), 0);
  EXPECT_EQ(policy->select(in), 1);  // the nearest end of the row first
  const auto tour = policy->planned_tour();
  ASSERT_EQ(tour.size(), 3u);
  EXPECT_EQ(tour[0].position, nodes[1].viewpoint.position);
  EXPECT_EQ(tour[1].position, nodes[2].viewpoint.position);
  EXPECT_EQ(tour[2].position, nodes[0].viewpoint.position);
  // Asked again in the same decision (the planner could not reach the choice): the best score.
  EXPECT_EQ(policy->select(in), 2);
  in.step = 1;
  nodes[0].kind = ActionNode::Kind::shortcut;
  EXPECT_EQ(policy->select(in), 0);
  // Without a map there is no tour: the best score.
  nodes[0].kind = ActionNode::Kind::exploration;
  in.map = nullptr;
  in.step = 2;
  EXPECT_EQ(policy->select(in), 2);
}

TEST(GreedyScorePolicy, WithCommitKeepsItsChoiceWhileTheScoresFlip) {
  const Settings settings;
  std::vector<ActionNode> nodes(3);
  nodes[0].viewpoint.position = V(6, 2, 1.2), nodes[0].viewpoint.score = 10;
  nodes[1].viewpoint.position = V(1, 2, 1.2), nodes[1].viewpoint.score = 9;
  nodes[2].viewpoint.position = V(4, 0.5, 1.2), nodes[2].viewpoint.score = 0;
  for (const bool commit : {true, false}) {
    StageConfig sc = StageConfig::of_type("greedy_score");
    sc.key_path = "pipeline.selection_policy";
    sc.node["commit"] = commit;
    auto policy = registry().create<SelectionPolicy>(sc, settings);
    SelectionInput in;
    in.nodes = &nodes;
    in.pose = Pose::from_position_yaw(V(3.5, 2, 1.2), 0);
    nodes[0].viewpoint.score = 10, nodes[1].viewpoint.score = 9;
    EXPECT_EQ(policy->select(in), 0);
    // A leg later the two near-equal nodes swap: greedy flips, the committed policy flies on.
    in.pose = Pose::from_position_yaw(V(4.5, 2, 1.2), 0);
    nodes[0].viewpoint.score = 9, nodes[1].viewpoint.score = 10;
    EXPECT_EQ(policy->select(in), commit ? 0 : 1) << "commit " << commit;
  }
}

TEST(NearestPolicy, ChoosesTheShortestSafePathAndPrefersShortcuts) {
  const Settings settings;
  StageConfig sc = StageConfig::of_type("nearest");
  sc.key_path = "pipeline.selection_policy";
  auto policy = registry().create<SelectionPolicy>(sc, settings);
  std::vector<ActionNode> nodes(3);
  nodes[0].path_length = 4.0;
  nodes[1].path_length = 2.5;
  nodes[2].path_length = -1.0;  // none given: the straight line from the pose counts
  nodes[2].viewpoint.position = V(3, 0, 0);
  SelectionInput in;
  in.nodes = &nodes;
  in.pose = Pose::from_position_yaw(V(0, 0, 0), 0);
  EXPECT_EQ(policy->select(in), 1);
  nodes[2].viewpoint.position = V(1, 0, 0);
  EXPECT_EQ(policy->select(in), 2);
  nodes[0].kind = ActionNode::Kind::shortcut;
  EXPECT_EQ(policy->select(in), 0);
  std::vector<ActionNode> none;
  in.nodes = &none;
  EXPECT_EQ(policy->select(in), -1);
}

}  // namespace
}  // namespace qnav::exploration

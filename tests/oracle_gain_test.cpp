// oracle_gain: the greedy choice with each exploration node's IG replaced by the true one. A
// wall 1 m ahead in one direction and open space in the other: the estimated IG (what the
// generator scored) favours the wall, the rendered depth the open side; shortcut nodes keep
// their priority; it refuses to run without `oracle: true` or without a depth render.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "qnav/config/config.hpp"
#include "qnav/error.hpp"
#include "qnav/ground_truth.hpp"
#include "qnav/pipeline.hpp"
#include "stub_ground_truth.hpp"

using namespace qnav;

namespace {

PluginRegistry& registry() {
  static PluginRegistry reg({QNAV_BUILD_PLUGIN_DIR});
  return reg;
}

// Facing +x (|yaw| < 45°) the camera sees a wall 1 m away; any other way, nothing in range.
class WallTruth final : public test::StubGroundTruth {
 public:
  DepthImage depth_image(const Pose& pose) const override {
    if (!renders) return {};
    ++renders_asked;
    const bool wall = std::abs(pose.yaw()) < M_PI / 4;
    return DepthImage(256, 256, wall ? 1.0f : std::numeric_limits<float>::infinity());
  }
  bool renders = true;
  mutable int renders_asked = 0;
};

// A map that knows nothing, or everything (every voxel free).
class UniformMap final : public OccupancyMap {
 public:
  explicit UniformMap(VoxelState s) : state_(s) {}
  void reset() override {}
  void integrate(const DepthImage&, const Pose&, const CameraModel&) override {}
  VoxelState state(const Eigen::Vector3d&) const override { return state_; }
  VoxelState voxel_state(const Eigen::Vector3i&) const override { return state_; }
  double resolution() const override { return 0.1; }
  Eigen::AlignedBox3d known_bounds() const override { return {}; }
  std::uint64_t update_count() const override { return 0; }
  Eigen::AlignedBox3d changed_region(std::uint64_t) const override { return {}; }

 private:
  VoxelState state_;
};

ActionNode node(double yaw, double information, double score, ActionNode::Kind kind = ActionNode::Kind::exploration) {
  ActionNode n;
  n.kind = kind;
  n.viewpoint.position = {0, 0, 1};
  n.viewpoint.yaw = yaw;
  n.viewpoint.score = score;
  n.information = information;
  n.path_length = 0.5;
  n.cluster = 1;
  return n;
}

struct Made {
  Made(const std::string& yaml, const GroundTruth& truth) : config(Config::parse(yaml, "inline.yaml")) {
    policy = registry().create<SelectionPolicy>(config.stage("pipeline.selection_policy"), settings, &truth);
  }
  int select(const std::vector<ActionNode>& nodes, const OccupancyMap& map) {
    SelectionInput in;
    in.nodes = &nodes;
    in.map = &map;
    in.pose = Pose::from_position_yaw({0, 0, 1}, M_PI / 2);  // both nodes a quarter turn away
    return policy->select(in);
  }
  Config config;
  Settings settings;
  std::unique_ptr<SelectionPolicy> policy;
};

const char* kYaml = "pipeline:\n  selection_policy: {type: oracle_gain, oracle: true}\n";

}  // namespace

TEST(OracleGain, ChoosesTheViewThatReallySeesMost) {
  WallTruth truth;
  Made m(kYaml, truth);
  const UniformMap unknown(VoxelState::unknown);
  // The generator's estimate says the wall side sees twice as much (it cannot know the wall).
  const std::vector<ActionNode> nodes{node(0.0, 200, 199.9), node(M_PI, 100, 99.9)};
  EXPECT_EQ(m.select(nodes, unknown), 1);
  EXPECT_EQ(truth.renders_asked, 2);  // one render per exploration node
  // A shortcut node keeps its priority, and no render is needed then.
  std::vector<ActionNode> with_shortcut = nodes;
  with_shortcut.push_back(node(0.3, 0.5, 50.0, ActionNode::Kind::shortcut));
  EXPECT_EQ(m.select(with_shortcut, unknown), 2);
  EXPECT_EQ(truth.renders_asked, 2);
  // A map that knows everything: no gain anywhere, so the shorter path decides (Eq. 3's
  // −λ_path·D), whatever the estimates say.
  const UniformMap known(VoxelState::free);
  std::vector<ActionNode> far_open = nodes;
  far_open[0].path_length = 2.0;
  EXPECT_EQ(m.select(far_open, known), 1);
  far_open[0].path_length = 0.5;
  far_open[1].path_length = 2.0;
  EXPECT_EQ(m.select(far_open, known), 0);
}

TEST(OracleGain, NeedsTheOracleFlagAndADepthRender) {
  WallTruth truth;
  EXPECT_THROW(Made("pipeline:\n  selection_policy: {type: oracle_gain}\n", truth), Error);
  EXPECT_THROW(Made("pipeline:\n  selection_policy: {type: oracle_gain, oracle: true, pixel_stride: 0}\n", truth),
               Error);
  truth.renders = false;
  Made m(kYaml, truth);
  const UniformMap unknown(VoxelState::unknown);
  try {
    m.select({node(0.0, 1, 1)}, unknown);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("depth"), std::string::npos) << e.what();
  }
}

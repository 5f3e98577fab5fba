// The top-level sections: base.yaml carries the paper's values; unknown keys are errors.
#include <gtest/gtest.h>

#include "qnav/config/config.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"

using namespace qnav;

namespace {

const std::string kBase = std::string(QNAV_SOURCE_DIR) + "/configs/base.yaml";

TEST(Settings, BaseYamlHoldsThePapersSettings) {
  const Settings s = Settings::from_config(Config::load(kBase));
  EXPECT_EQ(s.camera.width, 256);
  EXPECT_EQ(s.camera.height, 256);
  EXPECT_DOUBLE_EQ(s.camera.hfov_deg, 90.0);
  EXPECT_DOUBLE_EQ(s.camera.vfov_deg, 90.0);
  EXPECT_DOUBLE_EQ(s.map.resolution, 0.1);
  EXPECT_EQ(s.task.step_limit, 150);
  EXPECT_DOUBLE_EQ(s.task.success_distance, 1.5);
  EXPECT_DOUBLE_EQ(s.viewpoints.lambda_ig, 1.0);
  EXPECT_DOUBLE_EQ(s.viewpoints.lambda_cov, 1.0);
  EXPECT_DOUBLE_EQ(s.viewpoints.lambda_yaw, 0.3);
  EXPECT_DOUBLE_EQ(s.viewpoints.lambda_path, 0.1);
  EXPECT_DOUBLE_EQ(s.viewpoints.spacing, 0.5);
  EXPECT_DOUBLE_EQ(s.viewpoints.yaw_step_deg, 30.0);
  EXPECT_DOUBLE_EQ(s.reward.omega_d, 1.0);
  EXPECT_DOUBLE_EQ(s.reward.omega_s, 0.01);
  EXPECT_DOUBLE_EQ(s.agent.v_max, 2.0);
  EXPECT_EQ(s.policy.hidden_size, 128);
  EXPECT_EQ(s.policy.layers, 2);
  EXPECT_EQ(s.policy.heads, 4);
  // The values come from base.yaml itself, not only from the schema defaults.
  const Config c = Config::load(kBase);
  for (const char* key : {"camera.width", "map.resolution", "task.step_limit", "task.success_distance",
                          "viewpoints.lambda_yaw", "reward.omega_s", "agent.v_max", "policy.heads"})
    EXPECT_NE(c.origin(key).find("base.yaml:"), std::string::npos) << key;
}

TEST(Settings, CameraModelFromFov) {
  const CameraModel m = Settings::from_config(Config::load(kBase)).camera.model();
  EXPECT_NEAR(m.fx, 128.0, 1e-9);  // 90° over 256 px: f = 128 / tan(45°)
  EXPECT_NEAR(m.cx, 127.5, 1e-9);
}

TEST(Settings, OverridesReachTheSettings) {
  const Settings s = Settings::from_config(Config::load(kBase, {"camera.width=128", "seed=7"}));
  EXPECT_EQ(s.camera.width, 128);
  EXPECT_EQ(s.seed, 7);
}

TEST(Settings, UnknownSectionsAndKeysAreErrors) {
  try {
    Settings::from_config(Config::parse("camra: {width: 3}\n", "x.yaml"));
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("x.yaml:1: camra: unknown top-level key (did you mean 'camera'?)"),
              std::string::npos)
        << e.what();
  }
  try {
    Settings::from_config(Config::load(kBase, {"task.step_limt=3"}));
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("override 'task.step_limt=3': task.step_limt: unknown key (did you mean "
                                         "'step_limit'?)"),
              std::string::npos)
        << e.what();
  }
}

TEST(Settings, CrossKeyChecks) {
  EXPECT_THROW(Settings::from_config(Config::load(kBase, {"camera.min_depth=5", "camera.max_depth=2"})), ConfigError);
  EXPECT_THROW(Settings::from_config(Config::load(kBase, {"policy.heads=3"})), ConfigError);
  EXPECT_THROW(Settings::from_config(Config::load(kBase, {"seed=abc"})), ConfigError);
}

}  // namespace

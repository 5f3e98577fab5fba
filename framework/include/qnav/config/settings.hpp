#pragma once
// The framework's own config sections (everything at the top level except `pipeline`), with
// the paper's values as defaults (Section "Simulation Setup", "Implementation Details").
// They are declared with ParamSpec like plugin parameters, so they are checked as strictly and
// documented in the same generated reference. Plugins read them through PluginContext.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "qnav/config/param_spec.hpp"
#include "qnav/memory/memory_options.hpp"
#include "qnav/types/camera.hpp"

namespace qnav {

class Config;

struct CameraSettings {
  int width = 256, height = 256;
  double hfov_deg = 90.0, vfov_deg = 90.0;
  double rate_hz = 10.0;       // frames handed to the navigation loop per second of flight
  double min_depth = 0.1, max_depth = 10.0;
  double depth_noise_std = 0.0;  // metres, Gaussian, applied by the environment
  CameraModel model() const;
};

struct TaskSettings {
  int step_limit = 150;           // decisions per episode
  double success_distance = 1.5;  // epsilon of the success condition, metres
  double max_flight_time = 0.0;   // seconds of flight per episode, 0 = no limit
  double initial_scan_deg = 0.0;  // turn in place by this much before the first decision, 0 = off
};

struct AgentSettings {
  double body_radius = 0.2;  // collision radius, metres
  double v_max = 2.0;        // velocity limit, m/s
  double a_max = 2.0;        // acceleration limit, m/s^2
  double yaw_rate_max_deg = 90.0;
};

struct MapSettings {
  double resolution = 0.1;  // occupancy voxel size, metres
  double max_range = 4.5;   // depth integration range, metres
};

// Eq. 3 and Eq. 4 weights and the cylindrical sampling of viewpoints.
struct ViewpointSettings {
  double lambda_ig = 1.0, lambda_cov = 1.0, lambda_yaw = 0.3, lambda_path = 0.1;
  // The exploration score: Eq. 3's sum, or IG discounted by exp(-lambda_discount * D).
  bool discounted = false;
  double lambda_discount = 0.1;
  double spacing = 0.5;       // metres between viewpoints along a cluster
  double yaw_step_deg = 30.0;
};

// Eq. 2: r = r^g + omega_d (d_{t-1} - d_t) - omega_s.
struct RewardSettings {
  double omega_d = 1.0, omega_s = 0.01;
  double goal_reward = 10.0;  // r^g; the paper does not state its value
};

// Graph encoder + pointer decoder sizes ("Implementation Details").
struct PolicySettings {
  int hidden_size = 128, layers = 2, heads = 4, decoder_layers = 2;
  bool cross_layer = true;  // Eq. 7 (false: the "w/o Obj-to-Obs Feature Fusion" ablation)
  bool score_prior = false; // a residual on memory_greedy's preference (docs/learned_policy.md)
};

// `qnav dataset`: which split to generate and where datasets live.
struct DatasetSettings {
  std::string split = "test";
  int episodes_per_difficulty = 10;
  std::string root = "data/datasets";
};

// `qnav eval`: where results go and which episodes run.
struct EvalSettings {
  std::string out;            // "" = results/<config file stem>
  int max_episodes = 0;       // 0 = all
  std::vector<std::string> difficulties{"easy", "medium", "hard"};
  std::vector<std::string> episode_ids;  // empty = all
  bool pictures = true;
  std::string map_pictures = "episode";  // "episode", "decisions" or "none"
  int max_planning_failures = 5;
  bool memory_json = false;
  bool flight_pictures = false;  // pictures/<episode>_flight.png: speed and acceleration over time  // write the memory graph per decision: <out>/memory/<episode>/decision_NNN.json
  int workers = 0;                    // worker processes; 0 = the cores available (available_cores())
  double episode_time_limit_s = 0.0;  // per episode, enforced by killing its worker; 0 = none
};

// `qnav explore`: the exploration benchmark (explored fraction against distance flown).
struct ExploreSettings {
  std::string out;
  double max_path_length = 40.0;
  int max_decisions = 300;
  int max_scenes = 0;
  int starts_per_scene = 1;
  int bootstrap_resamples = 2000;
  bool pictures = true;  // pictures/<config>_<scene>.png
};

struct Settings {
  std::int64_t seed = 0;
  CameraSettings camera;
  TaskSettings task;
  AgentSettings agent;
  MapSettings map;
  ViewpointSettings viewpoints;
  RewardSettings reward;
  PolicySettings policy;
  DatasetSettings dataset;
  EvalSettings eval;
  ExploreSettings explore;
  MemoryOptions memory;      // `memory:` the memory graph's update rules
  ShortcutOptions shortcut;  // `shortcut:` the shortcut-node trigger

  // Validates every top-level section of `config` (unknown sections and keys are errors).
  static Settings from_config(const Config& config);
};

// Section name -> declared keys, in documentation order. `seed` is the top-level scalar.
const std::vector<std::pair<std::string, ParamList>>& settings_schema();
// Top-level keys that are not settings sections (`seed`, `pipeline`, and `templates`: blocks
// kept only for ${...} interpolation, e.g. one matcher's settings shared by two stages).
const std::vector<std::string>& reserved_top_level_keys();

}  // namespace qnav

#pragma once
// Whether an episode dataset on disk was made with the config at hand. A dataset fixes more
// than its episode list: the camera renders its goal images, the body radius and the map
// resolution decide its free start voxels and its shortest paths L, the success distance its
// success region. Evaluating a config whose settings differ would compare an agent against
// episodes and an SPL denominator made for another agent, so every such setting is recorded
// in episodes.json and checked before an evaluation.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "qnav/config/settings.hpp"
#include "qnav/episode_io.hpp"

namespace qnav {

// The settings that shape episodes, by key path: camera.width, camera.height,
// camera.hfov_deg, camera.vfov_deg, camera.min_depth and camera.max_depth (the goal images
// are rendered with them: nothing beyond max_depth or nearer than min_depth is drawn),
// agent.body_radius and map.resolution (free start voxels and L), task.success_distance (the
// success region L ends in). camera.depth_noise_std and camera.rate_hz only touch the
// observations of a run, never a goal image or an episode, so they are left out.
std::map<std::string, double> episode_settings(const Settings& settings);

// The config's pipeline.environment section as a dataset records it and is checked against:
// YAML text, less the keys whose declaration in `parameters` (the environment plugin's) is
// outside_dataset_record(): they say how fast frames are made, not what is in them (the
// simulator's render_threads and scene_cache change no pixel; rays, the ray kernel, at most
// float roundings of a few depth pixels, tests/sim/ray_kernels_test.cpp). Changing one of
// those must not make `qnav eval` refuse a dataset.
std::string dataset_environment_yaml(const YAML::Node& environment, const ParamList& parameters);

struct DatasetMismatch {
  std::string key;            // "seed", "dataset.episodes_per_difficulty", "pipeline.environment", "camera.width", ...
  std::string dataset_value;  // "(not recorded)" for a dataset written before qnav recorded the key
  std::string config_value;
};

// Every difference between what `dataset` was generated with and `settings` plus
// `environment_yaml` (the config's pipeline.environment section as YAML). A dataset that
// predates the environment record is not held to it; one that predates the settings record
// differs in every setting.
std::vector<DatasetMismatch> dataset_mismatches(const Dataset& dataset, const Settings& settings,
                                                const std::string& environment_yaml);

// "DIR/episodes.json: generated with other settings than CONFIG: camera.width is 128 in the
// dataset but 256 in the config; ...; regenerate it with 'qnav dataset CONFIG --force' (same
// overrides) or point dataset.root elsewhere". "" when `mismatches` is empty.
std::string dataset_mismatch_message(const std::filesystem::path& dataset_dir, const std::string& config_file,
                                     const std::vector<DatasetMismatch>& mismatches);

}  // namespace qnav

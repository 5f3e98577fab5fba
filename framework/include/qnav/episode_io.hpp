#pragma once
// Episode datasets on disk: DIR/episodes.json (habitat InstanceImageNav-like fields) plus
// DIR/goal_images/<episode_id>.png.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "qnav/types/episode.hpp"

namespace qnav {

struct Dataset {
  std::string name;   // environment dataset name, e.g. "apartment"
  std::string split;  // "train" / "test"
  std::uint64_t seed = 0;
  std::string environment_config;  // the environment stage's YAML it was generated with
  int episodes_per_difficulty = 0; // as requested (a split may hold fewer if scenes ran out)
  // The framework settings that shaped the episodes, by key path (episode_settings() in
  // dataset_check.hpp); empty for a dataset written before qnav recorded them.
  std::map<std::string, double> episode_settings;
  std::vector<Episode> episodes;
};

void write_dataset(const std::filesystem::path& dir, const Dataset& dataset);
// Throws Error naming the file and the episode index for a missing or malformed field.
Dataset read_dataset(const std::filesystem::path& dir);
// 16 hex digits that change with any field of the dataset: its request (seed, count,
// environment config, episode settings) and every episode (ids, starts, goals, goal image
// names and camera poses). Goal images are renders of those poses with the recorded settings,
// so their pixels are not read. Stable across a write and a read of the same dataset file.
std::string dataset_fingerprint(const Dataset& dataset);
// DIR for a dataset: <root>/<name>/<split>
std::filesystem::path dataset_dir(const std::filesystem::path& root, const std::string& name, const std::string& split);

// The scenes a trainer holds out for validation: `fraction` of the distinct ids in `scenes`
// (rounded, at least one when there are two or more, none otherwise), drawn with `seed`,
// sorted. The same scenes and seed always give the same answer.
std::vector<std::string> held_out_scenes(std::vector<std::string> scenes, double fraction, std::uint64_t seed);

}  // namespace qnav

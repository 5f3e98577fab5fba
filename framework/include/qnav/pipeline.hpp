#pragma once
// The configured pipeline: the `pipeline:` section of a config turned into plugin instances.
// Slots follow the paper's data flow (DESIGN.md): environment -> map -> detector -> encoders ->
// node generators -> selection policy -> trajectory planner -> stop criterion.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "qnav/config/config.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/detector.hpp"
#include "qnav/stages/encoders.hpp"
#include "qnav/stages/environment.hpp"
#include "qnav/stages/feature_matcher.hpp"
#include "qnav/stages/node_generator.hpp"
#include "qnav/stages/occupancy_map.hpp"
#include "qnav/stages/selection_policy.hpp"
#include "qnav/stages/stop_criterion.hpp"
#include "qnav/stages/trajectory_planner.hpp"

namespace qnav {

// One key under `pipeline:`.
struct PipelineSlot {
  std::string key;    // YAML key, e.g. "occupancy_map"
  std::string stage;  // interface kStageName
  bool named = false; // a map of named instances (node_generators), each with its own type
  std::string doc;
};
const std::vector<PipelineSlot>& pipeline_slots();

// One configured plugin instance, validated.
struct PipelineEntry {
  std::string key_path;  // "pipeline.node_generators.frontier"
  std::string stage;
  const PluginInfo* info = nullptr;
  Params params;
};

class Pipeline {
 public:
  // Validates the settings and every stage's parameters without creating anything.
  static std::vector<PipelineEntry> check(const Config& config, const PluginRegistry& registry);
  // Validates and creates every configured stage. The pipeline stays where it is built
  // (plugins keep a pointer to its settings); `registry` must outlive it.
  static std::unique_ptr<Pipeline> build(const Config& config, const PluginRegistry& registry);

  Pipeline() = default;
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  Settings settings;
  std::vector<PipelineEntry> entries;
  std::unique_ptr<Environment> environment;
  std::unique_ptr<OccupancyMap> occupancy_map;
  std::unique_ptr<Detector> detector;
  std::unique_ptr<ObservationEncoder> observation_encoder;
  std::unique_ptr<ObjectEncoder> object_encoder;
  std::unique_ptr<LabelEncoder> label_encoder;
  std::unique_ptr<FeatureMatcher> feature_matcher;
  std::vector<std::pair<std::string, std::unique_ptr<NodeGenerator>>> node_generators;
  std::unique_ptr<SelectionPolicy> selection_policy;
  std::unique_ptr<TrajectoryPlanner> trajectory_planner;
  std::unique_ptr<StopCriterion> stop_criterion;
};

// The pipeline as readable text: each slot, its type, the .so and the effective parameters.
std::string describe_pipeline(const std::vector<PipelineEntry>& entries);

}  // namespace qnav

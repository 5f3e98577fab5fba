// Building the configured pipeline from the `pipeline:` section.
#include "qnav/pipeline.hpp"

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "qnav/config/params.hpp"

namespace qnav {

const std::vector<PipelineSlot>& pipeline_slots() {
  static const std::vector<PipelineSlot> slots = {
      {"environment", Environment::kStageName, false, "the world: simulator scene, scan or real drone"},
      {"occupancy_map", OccupancyMap::kStageName, false, "online 3D occupancy grid"},
      {"detector", Detector::kStageName, false, "2D object detector for the object layer"},
      {"observation_encoder", ObservationEncoder::kStageName, false, "whole-frame embedding r^obs"},
      {"object_encoder", ObjectEncoder::kStageName, false, "per-object visual feature r^obj"},
      {"label_encoder", LabelEncoder::kStageName, false, "category label embedding c^obj"},
      {"feature_matcher", FeatureMatcher::kStageName, false, "goal-image keypoint matching"},
      {"node_generators", NodeGenerator::kStageName, true, "named action-node generators (exploration, shortcut)"},
      {"selection_policy", SelectionPolicy::kStageName, false, "picks one action node per decision"},
      {"trajectory_planner", TrajectoryPlanner::kStageName, false, "viewpoint -> flyable trajectory"},
      {"stop_criterion", StopCriterion::kStageName, false, "decides when the goal is in view"},
  };
  return slots;
}

namespace {

// Every configured stage instance as (slot, key path), in data-flow order.
std::vector<std::pair<const PipelineSlot*, std::string>> configured_stages(const Config& config) {
  std::vector<std::pair<const PipelineSlot*, std::string>> out;
  const YAML::Node pipeline = config.at("pipeline");
  if (!pipeline.IsDefined() || pipeline.IsNull()) return out;
  if (!pipeline.IsMap())
    throw ConfigError(config.origin("pipeline") + ": pipeline: expected a map of stages");
  std::vector<std::string> keys;
  for (const auto& s : pipeline_slots()) keys.push_back(s.key);
  for (const auto& kv : pipeline) {
    const std::string key = kv.first.as<std::string>();
    if (std::find(keys.begin(), keys.end(), key) != keys.end()) continue;
    const std::string guess = closest_match(key, keys);
    std::string list;
    for (const auto& k : keys) list += (list.empty() ? "" : ", ") + k;
    throw ConfigError(config.origin("pipeline." + key) + ": pipeline." + key + ": unknown stage" +
                      (guess.empty() ? "" : " (did you mean '" + guess + "'?)") + "; stages: " + list);
  }
  for (const auto& slot : pipeline_slots()) {
    const YAML::Node n = pipeline[slot.key];
    if (!n.IsDefined() || n.IsNull()) continue;
    const std::string path = "pipeline." + slot.key;
    if (!slot.named) {
      out.emplace_back(&slot, path);
      continue;
    }
    if (!n.IsMap())
      throw ConfigError(config.origin(path) + ": " + path + ": expected a map of named " + slot.stage +
                        " instances, e.g. {frontier: {type: ...}}");
    for (const auto& inst : n) {
      if (inst.second.IsNull()) continue;
      out.emplace_back(&slot, path + "." + inst.first.as<std::string>());
    }
  }
  return out;
}

// Every configured slot must be used by the navigation loop: a stage that is built and then
// silently ignored would make an ablation measure nothing. The loop calls the encoders and the
// feature matcher only for the memory graph's object layer and shortcut nodes, which need a
// detector.
void check_slots_used(const Config& config, const Settings& settings, const std::vector<PipelineEntry>& entries) {
  auto has = [&](const std::string& key) {
    return std::any_of(entries.begin(), entries.end(), [&](const PipelineEntry& e) { return e.key_path == "pipeline." + key; });
  };
  const bool detector = has("detector");
  const std::pair<const char*, const char*> needs_detector[] = {
      {"object_encoder", "encodes detected objects (r^obj)"},
      {"label_encoder", "encodes detected labels (c^obj)"},
      {"feature_matcher", "triggers shortcut nodes on objects of the memory graph's object layer"},
  };
  for (const auto& [key, what] : needs_detector) {
    if (!has(key) || detector) continue;
    const std::string path = std::string("pipeline.") + key;
    throw ConfigError(config.origin(path) + ": " + path + ": configured but never used: the navigation loop " + what +
                      ", which needs pipeline.detector. Add a detector, or remove it with " + path +
                      "=null (a block shared by several stages belongs under templates:)");
  }
  if (has("feature_matcher") && !settings.shortcut.match_trigger)
    throw ConfigError(config.origin("pipeline.feature_matcher") +
                      ": pipeline.feature_matcher: configured but never used: shortcut.trigger is 'recognition'. Set "
                      "shortcut.trigger to match or either, or remove it with pipeline.feature_matcher=null");
}

}  // namespace

std::vector<PipelineEntry> Pipeline::check(const Config& config, const PluginRegistry& registry) {
  const Settings settings = Settings::from_config(config);
  std::vector<PipelineEntry> entries;
  for (const auto& [slot, path] : configured_stages(config)) {
    PipelineEntry e;
    e.key_path = path;
    e.stage = slot->stage;
    e.params = registry.validate(slot->stage, config.stage(path), &e.info);
    entries.push_back(std::move(e));
  }
  check_slots_used(config, settings, entries);
  return entries;
}

std::unique_ptr<Pipeline> Pipeline::build(const Config& config, const PluginRegistry& registry) {
  auto owned = std::make_unique<Pipeline>();
  Pipeline& p = *owned;
  p.settings = Settings::from_config(config);
  p.entries = check(config, registry);
  // The environment comes first: oracle plugins created after it receive its ground truth.
  const GroundTruth* truth = nullptr;
  for (const auto& e : p.entries)
    if (e.stage == Environment::kStageName) {
      p.environment = registry.create<Environment>(config.stage(e.key_path), p.settings);
      truth = p.environment->ground_truth();
    }
  for (const auto& e : p.entries) {
    const StageConfig sc = config.stage(e.key_path);
    const std::string slot = e.key_path.substr(std::string("pipeline.").size());
    if (e.stage == Environment::kStageName) continue;
    if (e.stage == NodeGenerator::kStageName) {
      p.node_generators.emplace_back(slot.substr(slot.find('.') + 1),
                                     registry.create<NodeGenerator>(sc, p.settings, truth));
    } else if (slot == "occupancy_map") {
      p.occupancy_map = registry.create<OccupancyMap>(sc, p.settings, truth);
    } else if (slot == "detector") {
      p.detector = registry.create<Detector>(sc, p.settings, truth);
    } else if (slot == "observation_encoder") {
      p.observation_encoder = registry.create<ObservationEncoder>(sc, p.settings, truth);
    } else if (slot == "object_encoder") {
      p.object_encoder = registry.create<ObjectEncoder>(sc, p.settings, truth);
    } else if (slot == "label_encoder") {
      p.label_encoder = registry.create<LabelEncoder>(sc, p.settings, truth);
    } else if (slot == "feature_matcher") {
      p.feature_matcher = registry.create<FeatureMatcher>(sc, p.settings, truth);
    } else if (slot == "selection_policy") {
      p.selection_policy = registry.create<SelectionPolicy>(sc, p.settings, truth);
    } else if (slot == "trajectory_planner") {
      p.trajectory_planner = registry.create<TrajectoryPlanner>(sc, p.settings, truth);
    } else if (slot == "stop_criterion") {
      p.stop_criterion = registry.create<StopCriterion>(sc, p.settings, truth);
    }
  }
  return owned;
}

std::string describe_pipeline(const std::vector<PipelineEntry>& entries) {
  std::ostringstream os;
  if (entries.empty()) os << "pipeline: no stages configured\n";
  for (const auto& e : entries) {
    os << e.key_path << ": " << e.info->type << "  [" << e.stage << ", "
       << (e.info->library.empty() ? std::string("built in") : std::filesystem::path(e.info->library).filename().string())
       << (e.info->oracle ? ", ORACLE" : "") << "]\n";
    for (const auto& [name, value] : e.params.items()) os << "    " << name << ": " << to_yaml_text(value) << "\n";
  }
  return os.str();
}

}  // namespace qnav

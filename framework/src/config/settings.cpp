// The framework's top-level config sections, declared like plugin parameters.
#include "qnav/config/settings.hpp"

#include <algorithm>

#include "qnav/config/config.hpp"
#include "qnav/config/params.hpp"

namespace qnav {

const std::vector<std::pair<std::string, ParamList>>& settings_schema() {
  static const std::vector<std::pair<std::string, ParamList>> schema = {
      {"camera",
       {param<int>("width", 256, "image width in pixels").range(8, 4096),
        param<int>("height", 256, "image height in pixels").range(8, 4096),
        param<double>("hfov_deg", 90.0, "horizontal field of view, degrees").range(10, 170),
        param<double>("vfov_deg", 90.0, "vertical field of view, degrees").range(10, 170),
        param<double>("rate_hz", 10.0, "camera frames handed to the navigation loop per second of flight").range(0.5, 200),
        param<double>("min_depth", 0.1, "nearest valid depth reading, metres").range(0.0, 10),
        param<double>("max_depth", 10.0, "farthest valid depth reading, metres").range(0.5, 100),
        param<double>("depth_noise_std", 0.0, "standard deviation of Gaussian depth noise, metres").range(0.0, 1.0)}},
      {"task",
       {param<int>("step_limit", 150, "maximum number of decisions per episode (paper: 150)").range(1, 100000),
        param<double>("max_flight_time", 0.0,
                      "the episode also ends (as step_limit) after this many seconds of flight, 0 = no limit: a "
                      "budget that is the same for planners whose decisions cover different flight times")
            .at_least(0),
        param<double>("success_distance", 1.5, "success radius around the goal instance, metres (paper: 1.5)")
            .range(0.1, 20),
        param<double>("initial_scan_deg", 0.0,
                      "before the first decision the drone turns in place by this many degrees (in turns of at "
                      "most 120), looking around its start; no decision is spent, only flight time. 0 = off")
            .range(0, 1080)}},
      {"agent",
       {param<double>("body_radius", 0.2, "collision radius of the quadrotor, metres").range(0.01, 2),
        param<double>("v_max", 2.0, "velocity limit, m/s (paper: 2)").range(0.05, 20),
        param<double>("a_max", 2.0, "acceleration limit, m/s^2").range(0.05, 50),
        param<double>("yaw_rate_max_deg", 90.0, "yaw rate limit, degrees/s").range(1, 1000)}},
      {"map",
       {param<double>("resolution", 0.1, "occupancy voxel size, metres (paper: 0.1)").range(0.01, 2),
        param<double>("max_range", 4.5, "depth integration range, metres").range(0.1, 50)}},
      {"viewpoints",
       {param<double>("lambda_ig", 1.0, "weight of information gain IG in Eq. 3").at_least(0),
        param<double>("lambda_cov", 1.0, "weight of box coverage Cov in Eq. 4").at_least(0),
        param<double>("lambda_yaw", 0.3, "weight of the yaw change |dpsi| in Eq. 3 and 4"),
        param<double>("lambda_path", 0.1, "weight of the path length D in Eq. 3 and 4").at_least(0),
        param<std::string>("utility", "sum",
                           "exploration score: sum (Eq. 3: lambda_ig*IG + lambda_yaw*|dpsi| - lambda_path*D) or "
                           "discounted (lambda_ig*IG*exp(-lambda_discount*D) + lambda_yaw*|dpsi|, lambda_path unused); "
                           "nearest_frontier scores -D either way")
            .one_of({"sum", "discounted"}),
        param<double>("lambda_discount", 0.1, "per-metre decay of IG in the discounted utility, 1/m").range(0, 10),
        param<double>("spacing", 0.5, "distance between viewpoints along a frontier cluster, metres").range(0.05, 10),
        param<double>("yaw_step_deg", 30.0, "yaw step between candidate headings, degrees").range(1, 180)}},
      {"reward",
       {param<double>("omega_d", 1.0, "weight of the dense progress reward r^d (Eq. 2)"),
        param<double>("omega_s", 0.01, "slack penalty per step r^s (Eq. 2)"),
        param<double>("goal_reward", 10.0, "sparse goal reward r^g on success (value not given in the paper)")}},
      {"policy",
       {param<int>("hidden_size", 128, "hidden feature size of encoder and decoder (paper: 128)").range(1, 4096),
        param<int>("layers", 2, "graph encoder layers L (paper: 2)").range(1, 16),
        param<int>("heads", 4, "attention heads (paper: 4)").range(1, 64),
        param<int>("decoder_layers", 2, "MLP layers of the pointer-network decoder (paper: 2)").range(1, 16),
        param<bool>("cross_layer", true,
                    "object-to-observation passing (Eq. 7); false trains the w/o Obj-to-Obs Feature Fusion ablation"),
        param<bool>("score_prior", false,
                    "train a residual on memory_greedy: the pointer's logits add a learned scale times its preference "
                    "(not in the paper)")}},
      {"dataset",
       {param<std::string>("split", "test", "benchmark split (paper: 80 train / 10 test scenes)").one_of({"train", "test"}),
        param<int>("episodes_per_difficulty", 10, "episodes per difficulty, balanced Easy / Medium / Hard").range(1, 100000),
        param<std::string>("root", "data/datasets", "folder holding <environment>/<split>/episodes.json")}},
      {"eval",
       {param<std::string>("out", "", "results folder ('' = results/<config file name>; {config} in it stands for that name)"),
        param<int>("max_episodes", 0, "evaluate at most this many episodes (0 = all)").at_least(0),
        param<std::vector<std::string>>("difficulties", std::vector<std::string>{"easy", "medium", "hard"},
                                        "difficulties to evaluate")
            .one_of({"easy", "medium", "hard"}),
        param<std::vector<std::string>>("episode_ids", std::vector<std::string>{},
                                        "evaluate only these episodes, e.g. [test_hard_006] ([] = all)"),
        param<bool>("pictures", true, "write a top-down picture per episode"),
        param<std::string>("map_pictures", "episode",
                           "3D occupancy map with the action nodes (Fig. 2 middle): per episode, per decision, or none")
            .one_of({"episode", "decisions", "none"}),
        param<int>("max_planning_failures", 5, "end an episode after this many decisions without a trajectory")
            .range(1, 1000),
        param<bool>("memory_json", false,
                    "write the memory graph after every decision as <out>/memory/<episode>/decision_NNN.json"),
        param<bool>("flight_pictures", false,
                    "write pictures/<episode>_flight.png: speed and acceleration over time, flown and commanded"),
        param<int>("workers", 0,
                   "episodes run at once, each in its own worker process (0 = the cores this process may use; 1 "
                   "without a time limit runs in the qnav process itself)")
            .range(0, 1024),
        param<double>("episode_time_limit_s", 0.0,
                      "wall-clock seconds an episode may take before its worker is killed and the episode recorded "
                      "as time_limit (0 = no limit; runs episodes in worker processes)")
            .at_least(0)}},
      {"explore",
       {param<std::string>("out", "", "results folder of `qnav explore` ('' = results/explore_<config names>)"),
        param<double>("max_path_length", 40.0, "each exploration run ends once this far has been flown, m").range(0.5, 10000),
        param<int>("max_decisions", 300, "... or after this many decisions").range(1, 100000),
        param<int>("max_scenes", 0, "explore at most this many scenes (0 = every scene of the split)").at_least(0),
        param<int>("starts_per_scene", 1,
                   "fly from the starts of the first this many episodes of each scene (more runs, a narrower "
                   "interval on the AUC)")
            .range(1, 1000),
        param<int>("bootstrap_resamples", 2000,
                   "resamples of the scenes for the AUC's 95% interval and the paired differences (0: none)")
            .range(0, 1000000),
        param<bool>("pictures", true,
                    "write pictures/<config>_<scene>.png (and <config>_<scene>_<episode>.png for further starts): "
                    "the flown path over the plan and the free space never observed")}},
      {"memory",
       {param<int>("frame_stride", MemoryOptions{}.frame_stride,
                   "also perceive every n-th frame along a flight (0: only the frame of each decision)")
            .range(0, 1000),
        param<double>("observation_similarity", MemoryOptions{}.observation_similarity,
                      "a frame less similar (cosine of r^obs) than this to every nearby observation node becomes a new one")
            .range(-1.0, 1.0),
        param<double>("observation_radius", MemoryOptions{}.observation_radius,
                      "only observation nodes this close to the frame are compared, m")
            .range(0.0, 1000),
        param<double>("min_detection_score", MemoryOptions{}.min_detection_score,
                      "detections below this score do not enter the object layer")
            .range(0.0, 1.0),
        param<int>("min_object_pixels", MemoryOptions{}.min_object_pixels,
                   "valid depth pixels a detection needs for its 3D box")
            .range(1, 1000000),
        param<double>("max_object_depth", MemoryOptions{}.max_object_depth, "farther detections are ignored, m")
            .range(0.1, 100),
        param<double>("depth_band", MemoryOptions{}.depth_band,
                      "mask pixels farther than this from the median depth are outliers, m")
            .range(0.01, 100),
        param<double>("box_percentile", MemoryOptions{}.box_percentile,
                      "the 3D box spans this..(1 - this) percentile of the back-projected points per axis")
            .range(0.0, 0.49),
        param<double>("merge_distance", MemoryOptions{}.merge_distance,
                      "a detection merges into an object node whose box overlaps it or whose centre is this close, m")
            .range(0.0, 100),
        param<double>("merge_similarity", MemoryOptions{}.merge_similarity,
                      "... and whose visual feature is at least this similar (cosine)")
            .range(-1.0, 1.0),
        param<double>("max_edge_distance", MemoryOptions{}.max_edge_distance,
                      "object-observation edges longer than this are not kept, m")
            .range(0.0, 1000),
        param<std::string>("recognition_view", MemoryOptions{}.recognise_best_view ? "best" : "kept",
                           "which visual similarity to the goal object recognises the goal instance (shortcut "
                           "trigger, suspect retrieval, goal_object stop): the best over the node's sightings, or the "
                           "kept highest-confidence detection's")
            .one_of({"best", "kept"}),
        param<std::string>("label_fusion", MemoryOptions{}.vote_labels ? "vote" : "confident",
                           "an object node's label: the one with the largest summed detection score over its "
                           "sightings (vote), or the highest-confidence detection's (confident, the paper's rule)")
            .one_of({"vote", "confident"}),
        param<std::string>("goal_object", MemoryOptions{}.goal_object_centred ? "centred" : "spanning",
                           "the goal object of I_g: the largest box centred on the image's centre column within "
                           "goal_centre_tolerance, none when no box is (centred), or the largest box spanning the "
                           "column, else the largest anywhere (spanning, the earlier rule)")
            .one_of({"centred", "spanning"}),
        param<double>("goal_centre_tolerance", MemoryOptions{}.goal_centre_tolerance,
                      "(centred) largest distance of the goal box's centre from the centre column, in half-widths "
                      "of the box")
            .range(0.0, 1.0),
        param<double>("context_scale", MemoryOptions{}.context_scale,
                      "the context strips left of, right of, above and below each detection (its surroundings, "
                      "compared with the goal object's in I_g), in widths and heights of its box; 0: off")
            .range(0.0, 4.0),
        param<int>("context_min_strips", MemoryOptions{}.context_min_strips,
                   "a sighting's context similarity counts only when it shares this many strips with the goal "
                   "object's in I_g (all of I_g's when it has fewer): a box filling the frame shows too little of "
                   "its surroundings (1: the earlier rule)")
            .range(1, 4)}},
      {"shortcut",
       {param<std::string>("trigger", "match",
                           "what makes an object a suspect: the goal matcher's count (match), the memory recognising a "
                           "detection as the goal object (recognition), or either")
            .one_of({"match", "recognition", "either"}),
        param<double>("recognition_similarity", ShortcutOptions{}.recognition_similarity,
                      "goal similarity of a detected object node that triggers a shortcut by recognition")
            .range(-1.0, 1.0),
        param<int>("min_count", ShortcutOptions{}.min_count,
                   "goal-matcher correspondences that trigger a shortcut (the matcher is pipeline.feature_matcher)")
            .range(1, 100000),
        param<std::string>("count", "inliers", "which count of the matcher to threshold").one_of({"inliers", "matches"}),
        param<double>("min_similarity", ShortcutOptions{}.min_similarity,
                      "the retrieved object node must be at least this similar to the goal object")
            .range(-1.0, 1.0),
        param<int>("max_inspections", ShortcutOptions{}.max_inspections,
                   "a suspect inspected this often without the stop firing is dropped")
            .range(1, 1000),
        param<int>("max_suspects", ShortcutOptions{}.max_suspects, "suspected objects kept at once").range(1, 1000)}},
  };
  return schema;
}

const std::vector<std::string>& reserved_top_level_keys() {
  static const std::vector<std::string> keys = {"seed", "pipeline", "templates"};
  return keys;
}

CameraModel CameraSettings::model() const {
  CameraModel m = CameraModel::from_fov(width, height, hfov_deg, vfov_deg);
  m.min_depth = min_depth;
  m.max_depth = max_depth;
  return m;
}

Settings Settings::from_config(const Config& config) {
  const YAML::Node& root = config.root();
  std::vector<std::string> known = reserved_top_level_keys();
  for (const auto& [name, specs] : settings_schema()) known.push_back(name);
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    const std::string guess = closest_match(key, known);
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    throw ConfigError(config.origin(key) + ": " + key + ": unknown top-level key" +
                      (guess.empty() ? "" : " (did you mean '" + guess + "'?)") + "; valid keys: " + list);
  }

  Settings s;
  if (const YAML::Node seed = root["seed"]) {
    YAML::Node holder(YAML::NodeType::Map);
    holder["seed"] = seed;
    const Params p = validate_params(holder, {param<int>("seed", 0, "random seed")}, "", config.origins());
    s.seed = p.get<std::int64_t>("seed");
  }
  auto section = [&](const std::string& name) {
    for (const auto& [n, specs] : settings_schema())
      if (n == name) return validate_params(config.at(name), specs, name, config.origins());
    throw ConfigError("internal: no settings section " + name);
  };
  const Params cam = section("camera");
  s.camera.width = cam.get_int("width");
  s.camera.height = cam.get_int("height");
  s.camera.hfov_deg = cam.get_double("hfov_deg");
  s.camera.vfov_deg = cam.get_double("vfov_deg");
  s.camera.rate_hz = cam.get_double("rate_hz");
  s.camera.min_depth = cam.get_double("min_depth");
  s.camera.max_depth = cam.get_double("max_depth");
  s.camera.depth_noise_std = cam.get_double("depth_noise_std");
  if (s.camera.min_depth >= s.camera.max_depth)
    throw ConfigError(config.origin("camera.min_depth") + ": camera.min_depth: " + std::to_string(s.camera.min_depth) +
                      " must be below camera.max_depth (" + std::to_string(s.camera.max_depth) + ")");
  const Params task = section("task");
  s.task.step_limit = task.get_int("step_limit");
  s.task.success_distance = task.get_double("success_distance");
  s.task.max_flight_time = task.get_double("max_flight_time");
  s.task.initial_scan_deg = task.get_double("initial_scan_deg");
  const Params agent = section("agent");
  s.agent.body_radius = agent.get_double("body_radius");
  s.agent.v_max = agent.get_double("v_max");
  s.agent.a_max = agent.get_double("a_max");
  s.agent.yaw_rate_max_deg = agent.get_double("yaw_rate_max_deg");
  const Params map = section("map");
  s.map.resolution = map.get_double("resolution");
  s.map.max_range = map.get_double("max_range");
  const Params vp = section("viewpoints");
  s.viewpoints.lambda_ig = vp.get_double("lambda_ig");
  s.viewpoints.lambda_cov = vp.get_double("lambda_cov");
  s.viewpoints.lambda_yaw = vp.get_double("lambda_yaw");
  s.viewpoints.lambda_path = vp.get_double("lambda_path");
  s.viewpoints.discounted = vp.get<std::string>("utility") == "discounted";
  s.viewpoints.lambda_discount = vp.get_double("lambda_discount");
  s.viewpoints.spacing = vp.get_double("spacing");
  s.viewpoints.yaw_step_deg = vp.get_double("yaw_step_deg");
  const Params rw = section("reward");
  s.reward.omega_d = rw.get_double("omega_d");
  s.reward.omega_s = rw.get_double("omega_s");
  s.reward.goal_reward = rw.get_double("goal_reward");
  const Params pol = section("policy");
  s.policy.hidden_size = pol.get_int("hidden_size");
  s.policy.layers = pol.get_int("layers");
  s.policy.heads = pol.get_int("heads");
  s.policy.decoder_layers = pol.get_int("decoder_layers");
  s.policy.cross_layer = pol.get<bool>("cross_layer");
  s.policy.score_prior = pol.get<bool>("score_prior");
  const Params ds = section("dataset");
  s.dataset.split = ds.get<std::string>("split");
  s.dataset.episodes_per_difficulty = ds.get_int("episodes_per_difficulty");
  s.dataset.root = ds.get<std::string>("root");
  const Params ev = section("eval");
  s.eval.out = ev.get<std::string>("out");
  s.eval.max_episodes = ev.get_int("max_episodes");
  s.eval.difficulties = ev.get<std::vector<std::string>>("difficulties");
  s.eval.episode_ids = ev.get<std::vector<std::string>>("episode_ids");
  s.eval.pictures = ev.get<bool>("pictures");
  s.eval.map_pictures = ev.get<std::string>("map_pictures");
  s.eval.max_planning_failures = ev.get_int("max_planning_failures");
  s.eval.memory_json = ev.get<bool>("memory_json");
  s.eval.flight_pictures = ev.get<bool>("flight_pictures");
  s.eval.workers = ev.get_int("workers");
  s.eval.episode_time_limit_s = ev.get_double("episode_time_limit_s");
  const Params ex = section("explore");
  s.explore.out = ex.get<std::string>("out");
  s.explore.pictures = ex.get<bool>("pictures");
  s.explore.max_path_length = ex.get_double("max_path_length");
  s.explore.max_decisions = ex.get_int("max_decisions");
  s.explore.max_scenes = ex.get_int("max_scenes");
  s.explore.starts_per_scene = ex.get_int("starts_per_scene");
  s.explore.bootstrap_resamples = ex.get_int("bootstrap_resamples");
  const Params mem = section("memory");
  s.memory.frame_stride = mem.get_int("frame_stride");
  s.memory.observation_similarity = mem.get_double("observation_similarity");
  s.memory.observation_radius = mem.get_double("observation_radius");
  s.memory.min_detection_score = mem.get_double("min_detection_score");
  s.memory.min_object_pixels = mem.get_int("min_object_pixels");
  s.memory.max_object_depth = mem.get_double("max_object_depth");
  s.memory.depth_band = mem.get_double("depth_band");
  s.memory.box_percentile = mem.get_double("box_percentile");
  s.memory.merge_distance = mem.get_double("merge_distance");
  s.memory.merge_similarity = mem.get_double("merge_similarity");
  s.memory.max_edge_distance = mem.get_double("max_edge_distance");
  s.memory.recognise_best_view = mem.get<std::string>("recognition_view") == "best";
  s.memory.vote_labels = mem.get<std::string>("label_fusion") == "vote";
  s.memory.goal_object_centred = mem.get<std::string>("goal_object") == "centred";
  s.memory.goal_centre_tolerance = mem.get_double("goal_centre_tolerance");
  s.memory.context_scale = mem.get_double("context_scale");
  s.memory.context_min_strips = mem.get_int("context_min_strips");
  const Params sc = section("shortcut");
  const std::string trigger = sc.get<std::string>("trigger");
  s.shortcut.match_trigger = trigger != "recognition";
  s.shortcut.recognition_trigger = trigger != "match";
  s.shortcut.recognition_similarity = sc.get_double("recognition_similarity");
  s.shortcut.min_count = sc.get_int("min_count");
  s.shortcut.count_inliers = sc.get<std::string>("count") == "inliers";
  s.shortcut.min_similarity = sc.get_double("min_similarity");
  s.shortcut.max_inspections = sc.get_int("max_inspections");
  s.shortcut.max_suspects = sc.get_int("max_suspects");
  if (s.policy.hidden_size % s.policy.heads != 0)
    throw ConfigError(config.origin("policy.heads") + ": policy.heads: " + std::to_string(s.policy.heads) +
                      " must divide policy.hidden_size (" + std::to_string(s.policy.hidden_size) + ")");
  return s;
}

}  // namespace qnav

// qnav dataset CONFIG ...; qnav eval CONFIG [--out DIR] ...
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>

#include "commands.hpp"
#include "qnav/config/config.hpp"
#include "qnav/dataset_check.hpp"
#include "qnav/episode_io.hpp"
#include "qnav/evaluation/evaluator.hpp"
#include "qnav/evaluation/exploration.hpp"
#include "qnav/evaluation/shards.hpp"
#include "qnav/evaluation/workers.hpp"
#include "qnav/image_io.hpp"
#include "qnav/pipeline.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/stages/environment.hpp"

namespace fs = std::filesystem;

namespace qnav::cli {

namespace {

// Splits off "--flag VALUE" and "--switch" options before the CONFIG/override arguments.
Args take_options(const Args& args, std::vector<std::pair<std::string, std::string>>& opts,
                  const std::vector<std::string>& with_value, const std::vector<std::string>& switches) {
  Args rest;
  for (size_t i = 0; i < args.size(); ++i) {
    if (std::find(with_value.begin(), with_value.end(), args[i]) != with_value.end() && i + 1 < args.size()) {
      opts.emplace_back(args[i], args[i + 1]);
      ++i;
    } else if (std::find(switches.begin(), switches.end(), args[i]) != switches.end()) {
      opts.emplace_back(args[i], "");
    } else {
      rest.push_back(args[i]);
    }
  }
  return rest;
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream f(file);
  f << text;
  if (!f) throw Error(file.string() + ": cannot write");
}

std::string option(const std::vector<std::pair<std::string, std::string>>& opts, const std::string& name, bool* present = nullptr) {
  for (const auto& [k, v] : opts)
    if (k == name) {
      if (present) *present = true;
      return v;
    }
  if (present) *present = false;
  return "";
}

// What the dataset records of the config's environment: its plugin's declarations say which
// keys are left out (an environment type the registry lacks records everything; building its
// pipeline names the missing plugin).
std::string environment_yaml(const Config& config) {
  const YAML::Node env = config.at("pipeline.environment");
  ParamList parameters;
  if (env.IsMap() && env["type"] && env["type"].IsScalar())
    if (const PluginInfo* info = PluginRegistry::global().find(Environment::kStageName, env["type"].as<std::string>()))
      parameters = info->parameters();
  return dataset_environment_yaml(env, parameters);
}

}  // namespace

void help_dataset() {
  std::cout << "usage: qnav dataset CONFIG [--force] [key.path=value ...]\n\n"
               "Generates the episode split named by dataset.split (train or test) with the config's\n"
               "environment: dataset.episodes_per_difficulty episodes per difficulty (Easy 1.5-4.5 m,\n"
               "Medium 4.5-7 m, Hard > 7 m), written to <dataset.root>/<environment>/<split>/ as\n"
               "episodes.json plus goal_images/*.png. An existing dataset is kept unless --force.\n";
}

int run_dataset(const Args& args) {
  std::vector<std::pair<std::string, std::string>> opts;
  const Args rest = take_options(args, opts, {}, {"--force"});
  std::string file, error;
  std::vector<std::string> overrides;
  if (!split_config_args(rest, file, overrides, error)) return usage_error("dataset: " + error, help_dataset);
  bool force = false;
  option(opts, "--force", &force);
  const Config config = Config::load(file, overrides);
  const auto owned = Pipeline::build(config, PluginRegistry::global());
  Pipeline& pipeline = *owned;
  if (!pipeline.environment) return fail("pipeline.environment: 'qnav dataset' needs an environment");
  const Settings& s = pipeline.settings;
  const fs::path dir = dataset_dir(s.dataset.root, pipeline.environment->dataset_name(), s.dataset.split);
  if (fs::exists(dir / "episodes.json") && !force) {
    const Dataset existing = read_dataset(dir);
    const std::string why =
        dataset_mismatch_message(dir, file, dataset_mismatches(existing, s, environment_yaml(config)));
    if (!why.empty()) return fail(why);
    std::cout << "dataset exists: " << (dir / "episodes.json").string() << " (" << existing.episodes.size()
              << " episodes); --force regenerates it\n";
    return 0;
  }
  DatasetRequest req;
  req.split = s.dataset.split;
  req.episodes_per_difficulty = s.dataset.episodes_per_difficulty;
  req.output_dir = dir;
  req.seed = static_cast<std::uint64_t>(s.seed);
  Dataset d;
  d.name = pipeline.environment->dataset_name();
  d.split = req.split;
  d.seed = req.seed;
  d.environment_config = environment_yaml(config);
  d.episodes_per_difficulty = req.episodes_per_difficulty;
  d.episode_settings = episode_settings(s);
  d.episodes = pipeline.environment->generate_episodes(req);
  write_dataset(dir, d);
  int count[3] = {0, 0, 0};
  for (const auto& e : d.episodes) ++count[static_cast<int>(e.difficulty)];
  std::cout << "wrote " << d.episodes.size() << " episodes (easy " << count[0] << ", medium " << count[1] << ", hard "
            << count[2] << ") to " << (dir / "episodes.json").string() << "\n";
  return 0;
}

void help_eval() {
  std::cout << "usage: qnav eval CONFIG [--out DIR] [--shard K/N] [key.path=value ...]\n\n"
               "Runs the configured pipeline on every episode of the dataset named by dataset.split\n"
               "and writes a results folder: config.yaml, episodes.jsonl (one line per finished\n"
               "episode; rerunning into the same folder resumes), summary.json, summary.md and\n"
               "pictures/<episode>.png (top-down) with pictures/<episode>_map.png (the 3D occupancy\n"
               "map and the last decision's action nodes; eval.map_pictures=decisions adds\n"
               "pictures/<episode>/decision_NNN.png). Default folder: eval.out, else\n"
               "results/<config file name>.\n"
               "Filter with eval.max_episodes=N, eval.difficulties=[easy] and eval.episode_ids=[test_hard_006].\n\n"
               "Episodes run in eval.workers worker processes at once (default: the cores available;\n"
               "1 runs them in this process), all into the one folder; the summary is the same for any\n"
               "count. eval.episode_time_limit_s=S kills an episode's worker after S seconds and records\n"
               "it as time_limit; an episode whose worker crashes gets no record (exit code 1), and\n"
               "rerunning the command runs it.\n\n"
               "  --shard K/N   evaluate every N-th selected episode from the K-th on (K = 1..N, dataset\n"
               "                order) into <folder>/shard_K_of_N; join the shards with\n"
               "                'qnav merge <folder> <folder>/shard_*_of_N' (docs/evaluation_at_scale.md).\n";
}

// Reads the dataset an eval or explore run needs and checks it was made with this config's
// seed, episode count, environment and every setting that shapes episodes; returns why not
// ("" when it matches).
std::string load_matching_dataset(const fs::path& dir, const std::string& file, const Config& config, const Settings& s,
                                  Dataset& dataset) {
  dataset = read_dataset(dir);
  return dataset_mismatch_message(dir, file, dataset_mismatches(dataset, s, environment_yaml(config)));
}

void help_explore() {
  std::cout << "usage: qnav explore CONFIG [CONFIG ...] [--out DIR] [key.path=value ...]\n\n"
               "The exploration benchmark. For each config, from the first episode's start of every\n"
               "scene of the dataset split (the first explore.starts_per_scene episodes' starts), the\n"
               "pipeline flies with no goal (stop_criterion may be\n"
               "null) until explore.max_path_length metres are flown, and the fraction of the scene's\n"
               "reachable free space that its occupancy map knows is recorded after every frame.\n"
               "Writes DIR/curves.csv (config, scene, start, metres, fraction), DIR/exploration.png\n"
               "(mean curves) and DIR/summary.md (normalised area under each mean curve with a 95%\n"
               "interval from resampling scenes, fractions at a quarter, half and all of the distance, the\n"
               "mean flight time of the runs that ended without an error (turns in place cost time,\n"
               "not distance),\n"
               "each config's paired AUC difference from the first, how the runs ended). Overrides\n"
               "apply to every config.\n"
               "Default folder: explore.out, else results/explore_<config names>.\n";
}

int run_explore(const Args& args) {
  std::vector<std::pair<std::string, std::string>> opts;
  const Args rest = take_options(args, opts, {"--out"}, {});
  std::vector<std::string> files, overrides;
  for (const auto& a : rest) (a.find('=') != std::string::npos ? overrides : files).push_back(a);
  if (files.empty()) return usage_error("explore: no config given", help_explore);
  std::vector<LabelledCurves> methods;
  double max_distance = 0.0;
  std::string out = option(opts, "--out");
  std::ostringstream table;
  bool header = false;
  std::ostringstream csv;
  csv << "config,scene,start,metres,fraction\n";
  std::ostringstream endings, oracles;
  int resamples = 0;
  std::uint64_t seed = 0;
  auto interval = [](double value, double low, double high, int resamples_used, bool sign = false) {
    std::ostringstream os;
    os << std::fixed << std::setprecision(3) << (sign ? std::showpos : std::noshowpos) << value << std::noshowpos;
    if (resamples_used > 0) os << " [" << low << ", " << high << "]";
    return os.str();
  };
  for (const auto& file : files) {
    const Config config = Config::load(file, overrides);
    const auto owned = Pipeline::build(config, PluginRegistry::global());
    Pipeline& pipeline = *owned;
    if (!pipeline.environment) return fail("pipeline.environment: 'qnav explore' needs an environment");
    const Settings& s = pipeline.settings;
    const fs::path dir = dataset_dir(s.dataset.root, pipeline.environment->dataset_name(), s.dataset.split);
    Dataset dataset;
    const std::string why = load_matching_dataset(dir, file, config, s, dataset);
    if (!why.empty()) return fail(why);
    if (out.empty()) out = s.explore.out;
    ExplorationOptions eo;
    eo.max_path_length = s.explore.max_path_length;
    eo.max_decisions = s.explore.max_decisions;
    eo.max_scenes = s.explore.max_scenes;
    eo.starts_per_scene = s.explore.starts_per_scene;
    eo.pictures = s.explore.pictures;
    resamples = s.explore.bootstrap_resamples;
    seed = static_cast<std::uint64_t>(s.seed);
    if (max_distance > 0 && max_distance != eo.max_path_length)
      return fail(file + ": explore.max_path_length differs between the configs; curves must share one axis");
    max_distance = eo.max_path_length;
    const std::string label = fs::path(file).stem().string();
    // A config that reads ground truth says so below the table (DESIGN.md: every table marks oracles).
    const std::string oracle = oracle_line(oracle_stages(pipeline.entries));
    if (!oracle.empty()) oracles << "- " << label << ": " << oracle << ".\n";
    LabelledCurves m{label, run_exploration(pipeline, dataset, eo)};
    const auto mean = mean_curve(m.curves, max_distance, 0.1);
    int collisions = 0, errors = 0;
    double flight_time = 0.0;  // summed over the runs that ended without an error (an error loses its outcome)
    for (const auto& c : m.curves) {
      collisions += c.termination.rfind("collision", 0) == 0;
      const bool error = c.termination.rfind("error", 0) == 0;
      errors += error;
      if (!error) flight_time += c.flight_time;
      for (const auto& [d, f] : c.points)
        csv << label << "," << c.scene_id << "," << c.episode_id << "," << d << "," << f << "\n";
      endings << "- " << label << " / " << c.scene_id << " from " << c.episode_id << ": " << c.termination << " ("
              << c.explorable_voxels
              << " free voxels, " << std::fixed << std::setprecision(1);
      if (!error) endings << c.flight_time << " s of flight, ";
      endings << c.wall_seconds << " s wall)\n";
    }
    if (!header) {
      table << "| config | scenes | runs | AUC [95% CI, scenes resampled] | explored at " << max_distance / 4
            << " m | at " << max_distance / 2 << " m | at " << max_distance
            << " m | mean flight time (s) | collisions | errors |\n|---|---|---|---|---|---|---|---|---|---|\n";
      header = true;
    }
    auto at = [&](double d) { return mean.empty() ? 0.0 : mean[std::min(mean.size() - 1, static_cast<size_t>(std::lround(d / 0.1)))]; };
    const AreaInterval auc = scene_bootstrap_area(m.curves, max_distance, 0.1, resamples, seed);
    table << "| " << label << " | " << auc.scenes << " | " << m.curves.size() << " | "
          << interval(area_under_curve(mean, 0.1), auc.ci.lo, auc.ci.hi, resamples) << " | " << std::fixed
          << std::setprecision(3) << at(max_distance / 4) << " | " << at(max_distance / 2) << " | " << at(max_distance)
          << " | " << std::setprecision(1);
    if (errors < static_cast<int>(m.curves.size()))
      table << flight_time / static_cast<double>(m.curves.size() - errors);
    else
      table << "-";
    table << " | " << collisions << " | " << errors << " |\n";
    methods.push_back(std::move(m));
  }
  // Every config against the first, over the same starts: the differences between configs are
  // far narrower than each AUC's own interval, since a scene's layout moves both alike.
  std::ostringstream paired;
  if (methods.size() > 1) {
    paired << "\n## Against " << methods.front().label
           << " (the same starts; per scene the mean AUC difference, scenes resampled)\n\n"
              "| config | AUC difference [95% CI] | scenes better / worse |\n|---|---|---|\n";
    for (size_t k = 1; k < methods.size(); ++k) {
      const PairedAreaInterval d =
          paired_scene_bootstrap_area(methods[k].curves, methods.front().curves, max_distance, 0.1, resamples, seed);
      paired << "| " << methods[k].label << " | " << interval(d.value, d.ci.lo, d.ci.hi, resamples, true) << " | "
             << d.better << " / " << d.worse << " |\n";
    }
  }
  if (out.empty()) {
    std::string name = "explore";
    for (const auto& f : files) name += "_" + fs::path(f).stem().string();
    out = (fs::path("results") / name).string();
  }
  fs::create_directories(out);
  write_text(fs::path(out) / "curves.csv", csv.str());
  for (const auto& m : methods) {
    std::set<std::string> drawn;  // scenes: the first start keeps the one-start name, further ones add their episode
    for (const auto& c : m.curves)
      if (!c.picture.empty()) {
        fs::create_directories(fs::path(out) / "pictures");
        const bool first = drawn.insert(c.scene_id).second;
        write_png(fs::path(out) / "pictures" /
                      (m.label + "_" + c.scene_id + (first ? "" : "_" + c.episode_id) + ".png"),
                  c.picture);
      }
  }
  write_png(fs::path(out) / "exploration.png", plot_exploration(methods, max_distance));
  std::ostringstream md;
  md << "# qnav explore\n\nExplored fraction of each scene's reachable free space (ground truth voxels at the map\n"
        "resolution) known to the online map, against metres flown; AUC: normalised area under the mean\n"
        "curve over [0, " << max_distance << "] m (a run that ended early keeps its last value).\n\n"
     << table.str() << (oracles.str().empty() ? "" : "\n" + oracles.str()) << paired.str()
     << "\n## How the runs ended\n\n" << endings.str();
  write_text(fs::path(out) / "summary.md", md.str());
  std::cout << table.str() << (oracles.str().empty() ? "" : "\n" + oracles.str()) << paired.str() << "\nresults: " << out
            << "/summary.md, " << out << "/curves.csv, " << out << "/exploration.png\n";
  return 0;
}

namespace {

// FNV-1a: a worker checks that it composed the very config its parent runs.
std::string text_hash(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  std::ostringstream os;
  os << std::hex << h;
  return os.str();
}

// The options every process of one `qnav eval` derives alike from the config and the folder.
EvaluationOptions eval_options(const Settings& s, const Environment& environment, const std::string& out) {
  EvaluationOptions opt;
  opt.dataset_dir = dataset_dir(s.dataset.root, environment.dataset_name(), s.dataset.split);
  opt.out_dir = out;
  opt.max_episodes = s.eval.max_episodes;
  opt.episode_ids = s.eval.episode_ids;
  opt.difficulties.clear();
  for (const auto& d : s.eval.difficulties) opt.difficulties.push_back(difficulty_from_string(d));
  opt.pictures = s.eval.pictures;
  opt.map_pictures = s.eval.map_pictures;
  return opt;
}

}  // namespace

std::string eval_results_folder(const std::string& file, const Settings& settings) {
  const std::string stem = fs::path(file).stem().string();
  if (settings.eval.out.empty()) return (fs::path("results") / stem).string();
  // "{config}" stands for the config file's name, so one override gives every config of a
  // `qnav table` its own folder (eval.out=results/test90/{config}).
  std::string out = settings.eval.out;
  for (size_t at = out.find("{config}"); at != std::string::npos; at = out.find("{config}", at + stem.size()))
    out.replace(at, 8, stem);
  return out;
}

int run_eval(const Args& args) {
  std::vector<std::pair<std::string, std::string>> opts;
  const Args rest = take_options(args, opts, {"--out", "--shard"}, {});
  std::string file, error;
  std::vector<std::string> overrides;
  if (!split_config_args(rest, file, overrides, error)) return usage_error("eval: " + error, help_eval);
  bool sharded = false;
  const std::string shard_arg = option(opts, "--shard", &sharded);
  const Shard shard = sharded ? parse_shard(shard_arg) : Shard{};
  const Config config = Config::load(file, overrides);
  const Settings settings = Settings::from_config(config);
  const int workers = settings.eval.workers > 0 ? settings.eval.workers : available_cores();
  // One worker without a time limit runs in this process (no process to restart, a debugger
  // sees the plugins); a time limit needs a worker process even alone, to kill it.
  const bool in_process = workers == 1 && settings.eval.episode_time_limit_s <= 0;
  std::unique_ptr<Pipeline> pipeline;
  std::unique_ptr<Environment> environment_only;
  std::vector<PipelineEntry> entries;
  const Environment* environment = nullptr;
  if (in_process) {
    pipeline = Pipeline::build(config, PluginRegistry::global());
    environment = pipeline->environment.get();
    entries = pipeline->entries;
  } else {
    // The workers build the pipelines; this process checks the whole config and creates only
    // the environment, which names the dataset.
    entries = Pipeline::check(config, PluginRegistry::global());
    for (const auto& e : entries)
      if (e.stage == Environment::kStageName)
        environment_only = PluginRegistry::global().create<Environment>(config.stage(e.key_path), settings);
    environment = environment_only.get();
  }
  if (!environment) return fail("pipeline.environment: 'qnav eval' needs an environment");
  std::string out = option(opts, "--out");
  if (out.empty()) out = eval_results_folder(file, settings);
  if (sharded) out = (fs::path(out) / shard_folder_name(shard)).string();
  EvaluationOptions opt = eval_options(settings, *environment, out);
  opt.shard = shard;
  opt.title = "qnav eval " + file + (sharded ? " --shard " + shard_arg : "");
  Dataset dataset;
  const std::string why = load_matching_dataset(opt.dataset_dir, file, config, settings, dataset);
  if (!why.empty()) return fail(why);
  EvaluationReport r;
  if (in_process) {
    r = evaluate(*pipeline, config.to_yaml(), dataset, opt);
  } else {
    WorkerOptions wo;
    wo.workers = workers;
    wo.episode_time_limit_s = settings.eval.episode_time_limit_s;
    // The same binary, a fresh process: it composes the same arguments in the same folder.
    wo.executable = "/proc/self/exe";
    wo.command = {fs::read_symlink("/proc/self/exe").string(), "eval-worker", file};
    wo.command.insert(wo.command.end(), overrides.begin(), overrides.end());
    wo.command.insert(wo.command.end(), {"--out", out, "--config-hash", text_hash(config.to_yaml()),
                                         "--dataset-fingerprint", dataset_fingerprint(dataset)});
    r = evaluate_in_workers(config.to_yaml(), dataset, oracle_stages(entries), opt, wo);
  }
  std::cout << summary_markdown(r.summary, opt.title) << "\n"
            << r.episodes << " episodes: " << r.run << " run now"
            << (in_process ? "" : " by " + std::to_string(workers) + " worker process" + (workers == 1 ? "" : "es"))
            << ", " << r.resumed << " resumed from " << out << ", " << r.errors << " ended by a plugin error";
  if (settings.eval.episode_time_limit_s > 0)
    std::cout << ", " << r.time_limited << " by eval.episode_time_limit_s";
  std::cout << "\nresults: " << out << "/summary.md, " << out << "/episodes.jsonl\n";
  if (opt.pictures) std::cout << "pictures: " << out << "/pictures/\n";
  if (!r.lost.empty()) {
    std::string list;
    for (const auto& l : r.lost) list += "\n  " + l;
    return fail(std::to_string(r.lost.size()) + " episode" + (r.lost.size() == 1 ? "" : "s") +
                " without a record: the worker running it died:" + list +
                "\nrerun the same command to run the missing episodes (the others are kept)");
  }
  return 0;
}

int run_eval_worker(const Args& args) {
  // Whatever stops this worker goes to the parent as "fatal": the run stops with the reason
  // instead of starting worker after worker.
  try {
    std::vector<std::pair<std::string, std::string>> opts;
    const Args rest = take_options(args, opts, {"--out", "--config-hash", "--dataset-fingerprint"}, {});
    std::string file, error;
    std::vector<std::string> overrides;
    if (!split_config_args(rest, file, overrides, error)) throw Error("eval-worker: " + error);
    const Config config = Config::load(file, overrides);
    if (text_hash(config.to_yaml()) != option(opts, "--config-hash"))
      throw Error(file + ": a worker composed another config than the run started with (was the file or one "
                  "of its defaults edited since?); rerun the command");
    const auto pipeline = Pipeline::build(config, PluginRegistry::global());
    if (!pipeline->environment) throw ConfigError("pipeline.environment: 'qnav eval' needs an environment");
    EvaluationOptions opt = eval_options(pipeline->settings, *pipeline->environment, option(opts, "--out"));
    opt.progress = false;
    Dataset dataset;
    const std::string why = load_matching_dataset(opt.dataset_dir, file, config, pipeline->settings, dataset);
    if (!why.empty()) throw Error(why);
    if (dataset_fingerprint(dataset) != option(opts, "--dataset-fingerprint"))
      throw Error(opt.dataset_dir.string() + ": the dataset changed since the run started; rerun the command");
    serve_episodes(*pipeline, dataset, opt, kWorkerFd);
    return 0;
  } catch (const std::exception& e) {
    send_worker_fatal(kWorkerFd, e.what());
    return 1;
  }
}

}  // namespace qnav::cli

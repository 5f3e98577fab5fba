// qnav dataset CONFIG ...; qnav eval CONFIG [--out DIR] ...
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "qnav/config/config.hpp"
#include "qnav/episode_io.hpp"
#include "qnav/evaluation/evaluator.hpp"
#include "qnav/pipeline.hpp"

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

std::string option(const std::vector<std::pair<std::string, std::string>>& opts, const std::string& name, bool* present = nullptr) {
  for (const auto& [k, v] : opts)
    if (k == name) {
      if (present) *present = true;
      return v;
    }
  if (present) *present = false;
  return "";
}

std::string environment_yaml(const Config& config) {
  YAML::Emitter e;
  e << config.at("pipeline.environment");
  return e.c_str();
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
    if (existing.episodes_per_difficulty != s.dataset.episodes_per_difficulty ||
        existing.seed != static_cast<std::uint64_t>(s.seed) || existing.environment_config != environment_yaml(config))
      return fail((dir / "episodes.json").string() + " exists with another request (" +
                  std::to_string(existing.episodes_per_difficulty) + " per difficulty, seed " +
                  std::to_string(existing.seed) + ", or another environment config); regenerate it with --force or " +
                  "set dataset.root elsewhere");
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
  d.episodes = pipeline.environment->generate_episodes(req);
  write_dataset(dir, d);
  int count[3] = {0, 0, 0};
  for (const auto& e : d.episodes) ++count[static_cast<int>(e.difficulty)];
  std::cout << "wrote " << d.episodes.size() << " episodes (easy " << count[0] << ", medium " << count[1] << ", hard "
            << count[2] << ") to " << (dir / "episodes.json").string() << "\n";
  return 0;
}

void help_eval() {
  std::cout << "usage: qnav eval CONFIG [--out DIR] [key.path=value ...]\n\n"
               "Runs the configured pipeline on every episode of the dataset named by dataset.split\n"
               "and writes a results folder: config.yaml, episodes.jsonl (one line per finished\n"
               "episode; rerunning into the same folder resumes), summary.json, summary.md and\n"
               "pictures/<episode>.png. Default folder: eval.out, else results/<config file name>.\n"
               "Filter with eval.max_episodes=N and eval.difficulties=[easy].\n";
}

int run_eval(const Args& args) {
  std::vector<std::pair<std::string, std::string>> opts;
  const Args rest = take_options(args, opts, {"--out"}, {});
  std::string file, error;
  std::vector<std::string> overrides;
  if (!split_config_args(rest, file, overrides, error)) return usage_error("eval: " + error, help_eval);
  const Config config = Config::load(file, overrides);
  const auto owned = Pipeline::build(config, PluginRegistry::global());
  Pipeline& pipeline = *owned;
  if (!pipeline.environment) return fail("pipeline.environment: 'qnav eval' needs an environment");
  const Settings& s = pipeline.settings;
  EvaluationOptions opt;
  opt.dataset_dir = dataset_dir(s.dataset.root, pipeline.environment->dataset_name(), s.dataset.split);
  const Dataset dataset = read_dataset(opt.dataset_dir);
  if (dataset.seed != static_cast<std::uint64_t>(s.seed))
    return fail(opt.dataset_dir.string() + ": generated with seed " + std::to_string(dataset.seed) +
                " but the config says seed " + std::to_string(s.seed) + "; run 'qnav dataset " + file + " --force'");
  if (dataset.episodes_per_difficulty != s.dataset.episodes_per_difficulty)
    return fail(opt.dataset_dir.string() + ": holds " + std::to_string(dataset.episodes_per_difficulty) +
                " episodes per difficulty but the config asks for " + std::to_string(s.dataset.episodes_per_difficulty) +
                "; run 'qnav dataset " + file + " --force' with the same settings");
  if (!dataset.environment_config.empty() && dataset.environment_config != environment_yaml(config))
    return fail(opt.dataset_dir.string() + ": generated with another environment config; regenerate it with 'qnav "
                "dataset " + file + " --force' or point dataset.root elsewhere");
  std::string out = option(opts, "--out");
  if (out.empty()) out = s.eval.out;
  if (out.empty()) out = (fs::path("results") / fs::path(file).stem()).string();
  opt.out_dir = out;
  opt.max_episodes = s.eval.max_episodes;
  opt.difficulties.clear();
  for (const auto& d : s.eval.difficulties) opt.difficulties.push_back(difficulty_from_string(d));
  opt.pictures = s.eval.pictures;
  opt.title = "qnav eval " + file;
  const EvaluationReport r = evaluate(pipeline, config.to_yaml(), dataset, opt);
  std::cout << summary_markdown(r.summary, opt.title) << "\n"
            << r.episodes << " episodes: " << r.run << " run now, " << r.resumed << " resumed from " << out << ", "
            << r.errors << " ended by a plugin error\n"
            << "results: " << out << "/summary.md, " << out << "/episodes.jsonl\n";
  if (opt.pictures) std::cout << "pictures: " << out << "/pictures/\n";
  return 0;
}

}  // namespace qnav::cli

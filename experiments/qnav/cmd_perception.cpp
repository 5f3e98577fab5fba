// qnav perception CONFIG [CONFIG ...] [--out DIR] [--frames N] [--episodes N] [--vocabulary V]
#include <filesystem>
#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "qnav/config/config.hpp"
#include "qnav/dataset_check.hpp"
#include "qnav/episode_io.hpp"
#include "qnav/error.hpp"
#include "qnav/evaluation/perception_report.hpp"
#include "qnav/pipeline.hpp"

namespace fs = std::filesystem;

namespace qnav::cli {

void help_perception() {
  std::cout << "usage: qnav perception CONFIG [CONFIG ...] [--out DIR] [--frames N] [--episodes N]\n"
               "                       [--vocabulary auto|open|coco80] [key.path=value ...]\n\n"
               "Measures each config's detector on the episodes of the dataset split (dataset.split) against\n"
               "the simulator's instance masks. Per episode: the start view, then N views (--frames,\n"
               "default 6) rendered without flying: half near the goal instance looking at it, half along\n"
               "the straight line start -> goal at 1.2 m looking towards it. An instance with at least the\n"
               "environment's min_visible_pixels (150) is present; a detection (score >= memory.\n"
               "min_detection_score) matches it at box IoU >= 0.5 when its label stands for the category:\n"
               "open-vocabulary labels are category names, COCO-80 labels go through a documented table\n"
               "(docs/perception_report.md), and categories COCO-80 cannot name are 'not in vocabulary'.\n"
               "--vocabulary auto reads a detector that reports class ids as COCO-80.\n"
               "Each episode's goal image also goes through the detector and the goal-object rule, seeded as\n"
               "in the episode, and the chosen goal object is judged against the goal's pixels in I_g.\n"
               "Writes DIR/summary.md, DIR/perception.csv and DIR/goal_descriptions.csv and prints the\n"
               "markdown; default folder\n"
               "results/perception/<config names>. Overrides apply to every config.\n";
}

namespace {
int parse_count(const std::string& flag, const std::string& value) {
  try {
    size_t used = 0;
    const int n = std::stoi(value, &used);
    if (used == value.size() && n >= 0) return n;
  } catch (const std::exception&) {
  }
  throw Error(flag + ": expected a count >= 0, got '" + value + "'");
}
}  // namespace

int run_perception(const Args& args) {
  std::vector<std::string> files, overrides;
  std::string out, vocabulary = "auto";
  PerceptionReportOptions opt;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const bool valued = a == "--out" || a == "--frames" || a == "--episodes" || a == "--vocabulary";
    if (valued) {
      if (i + 1 >= args.size()) return usage_error("perception: " + a + " needs a value", help_perception);
      const std::string& v = args[++i];
      if (a == "--out") out = v;
      if (a == "--frames") opt.views.frames = parse_count(a, v);
      if (a == "--episodes") opt.max_episodes = parse_count(a, v);
      if (a == "--vocabulary") vocabulary = v;
    } else if (a.rfind("--", 0) == 0) {
      return usage_error("perception: unknown option " + a, help_perception);
    } else {
      (a.find('=') != std::string::npos ? overrides : files).push_back(a);
    }
  }
  if (files.empty()) return usage_error("perception: no config given", help_perception);
  if (vocabulary != "auto") (void)label_vocabulary_from_string(vocabulary);  // fail before any work
  opt.vocabulary = vocabulary;
  std::vector<PerceptionReport> reports;
  for (const auto& file : files) {
    const Config config = Config::load(file, overrides);
    const auto owned = Pipeline::build(config, PluginRegistry::global());
    Pipeline& pipeline = *owned;
    if (!pipeline.environment) return fail("pipeline.environment: 'qnav perception' needs an environment");
    const Settings& s = pipeline.settings;
    const fs::path dir = dataset_dir(s.dataset.root, pipeline.environment->dataset_name(), s.dataset.split);
    Dataset dataset;
    const std::string why = load_matching_dataset(dir, file, config, s, dataset);
    if (!why.empty()) return fail(why);
    opt.views.seed = static_cast<std::uint64_t>(s.seed);
    opt.dataset_dir = dir;
    reports.push_back(run_perception_report(pipeline, dataset, fs::path(file).stem().string(), opt));
  }
  if (out.empty()) {
    std::string name;
    for (const auto& f : files) name += (name.empty() ? "" : "_") + fs::path(f).stem().string();
    out = (fs::path("results") / "perception" / name).string();
  }
  fs::create_directories(out);
  const std::string md = perception_markdown(reports);
  for (const auto& [name, text] : {std::pair<std::string, std::string>{"summary.md", md},
                                   std::pair<std::string, std::string>{"perception.csv", perception_csv(reports)},
                                   std::pair<std::string, std::string>{"goal_descriptions.csv",
                                                                       goal_descriptions_csv(reports)}}) {
    std::ofstream f(fs::path(out) / name);
    f << text;
    if (!f) return fail((fs::path(out) / name).string() + ": cannot write");
  }
  std::cout << md << "\nresults: " << out << "/summary.md, " << out << "/perception.csv, " << out
            << "/goal_descriptions.csv\n";
  return 0;
}

}  // namespace qnav::cli

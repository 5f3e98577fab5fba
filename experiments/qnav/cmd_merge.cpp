// qnav merge OUT SHARD_DIR...: the shards of one `qnav eval --shard K/N` split, as one results folder.
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "qnav/config/config.hpp"
#include "qnav/evaluation/evaluator.hpp"
#include "qnav/evaluation/shards.hpp"
#include "qnav/pipeline.hpp"

namespace fs = std::filesystem;

namespace qnav::cli {

void help_merge() {
  std::cout << "usage: qnav merge OUT SHARD_DIR [SHARD_DIR ...]\n\n"
               "Joins the results folders written by 'qnav eval CONFIG --shard K/N' (K = 1..N) into OUT:\n"
               "episodes.jsonl with every shard's records in the dataset's order, the pictures (hard\n"
               "links where possible), summary.json and summary.md, the same numbers one unsharded run\n"
               "writes. Refuses, naming the folder: shards of another config (outside eval:), dataset,\n"
               "episode selection or shard count; a shard given twice or not at all; an episode in two\n"
               "shards; an episode without a record (rerun that shard's command, then merge again).\n"
               "OUT may be the folder holding the shards (results/<config>); an unsharded 'qnav eval'\n"
               "into OUT then resumes from the merged records. Repeating a merge adds nothing.\n\n"
               "  qnav merge results/default results/default/shard_*_of_4\n";
}

int run_merge(const Args& args) {
  for (const auto& a : args)
    if (a.rfind("--", 0) == 0) return usage_error("merge: unknown option " + a, help_merge);
  if (args.size() < 2) return usage_error("merge: need OUT and at least one SHARD_DIR", help_merge);
  const fs::path out = args[0];
  const std::vector<fs::path> shards(args.begin() + 1, args.end());
  // The summary names the oracle stages of the shards' config, as `qnav eval` does.
  const auto oracles_of = [&](const std::string& config_yaml) {
    const Config config = Config::parse(config_yaml, (shards.front() / "config.yaml").string(), shards.front());
    return oracle_stages(Pipeline::check(config, PluginRegistry::global()));
  };
  const std::string title = "qnav merge " + out.string() + " (" + std::to_string(shards.size()) + " shards)";
  const MergeReport r = merge_shards(out, shards, oracles_of, title);
  std::cout << summary_markdown(r.summary, title) << "\n"
            << r.episodes << " episodes from " << r.shards << " shards, " << r.added << " records added to " << out.string()
            << "\nresults: " << out.string() << "/summary.md, " << out.string() << "/episodes.jsonl\n";
  return 0;
}

}  // namespace qnav::cli

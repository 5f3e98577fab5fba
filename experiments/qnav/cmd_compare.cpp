// qnav compare DIR_A DIR_B: two results folders of `qnav eval`, compared episode by episode
// (qnav/evaluation/paired_comparison.hpp).
#include <filesystem>
#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "qnav/error.hpp"
#include "qnav/evaluation/paired_comparison.hpp"
#include "qnav/evaluation/results_folder.hpp"

namespace fs = std::filesystem;

namespace qnav::cli {

void help_compare() {
  std::cout << "usage: qnav compare DIR_A DIR_B [--out FILE] [--seed S] [--resamples N]\n\n"
               "Compares two results folders of 'qnav eval' episode by episode, as paired samples: per\n"
               "difficulty and overall, the SR of each, the episodes one solves and the other does not,\n"
               "McNemar's exact test on those (p), the mean SPL of each and a paired bootstrap 95%\n"
               "interval of their difference; then every episode with different outcomes, with how each\n"
               "ended. A folder whose summary names oracle stages is marked ORACLE. Only episodes in\n"
               "both folders are compared (the others are listed); folders of different datasets\n"
               "(dataset.json) are refused.\n\n"
               "  --out FILE     also write the Markdown to FILE\n"
               "  --seed S       the bootstrap's seed (default 0)\n"
               "  --resamples N  bootstrap resamples (default 2000)\n\n"
               "  qnav compare results/ours results/ours_greedy\n";
}

int run_compare(const Args& args) {
  if (wants_help(args)) return help_compare(), 0;
  std::vector<fs::path> dirs;
  std::string out;
  std::uint64_t seed = 0;
  int resamples = 2000;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const bool has_value = i + 1 < args.size();
    try {
      if (a == "--out" && has_value) {
        out = args[++i];
      } else if (a == "--seed" && has_value) {
        seed = std::stoull(args[++i]);
      } else if (a == "--resamples" && has_value) {
        resamples = std::stoi(args[++i]);
        if (resamples < 1) return usage_error("compare: --resamples must be at least 1", help_compare);
      } else if (a.rfind("--", 0) == 0) {
        return usage_error("compare: unknown option or missing value: " + a, help_compare);
      } else {
        dirs.emplace_back(a);
      }
    } catch (const std::exception&) {
      return usage_error("compare: " + a + " needs a number, not '" + args[i] + "'", help_compare);
    }
  }
  if (dirs.size() != 2) return usage_error("compare: need two results folders", help_compare);
  try {
    std::vector<EpisodeRecord> records[2];
    std::string oracles[2];
    for (int k = 0; k < 2; ++k) {
      if (!fs::is_directory(dirs[k])) return fail("compare: " + dirs[k].string() + ": no such results folder");
      const fs::path jsonl = dirs[k] / "episodes.jsonl";
      if (!fs::exists(jsonl)) return fail("compare: " + jsonl.string() + ": no records (run 'qnav eval' first)");
      records[k] = read_records_file(jsonl).records;
      if (fs::exists(dirs[k] / "summary.json")) oracles[k] = oracle_line(read_summary(dirs[k]).oracles);
    }
    // Episode ids repeat across datasets: records of two datasets must not be paired.
    const fs::path stamp_a = dirs[0] / "dataset.json", stamp_b = dirs[1] / "dataset.json";
    if (fs::exists(stamp_a) && fs::exists(stamp_b)) {
      const DatasetStamp a = read_dataset_stamp(stamp_a), b = read_dataset_stamp(stamp_b);
      if (a.fingerprint != b.fingerprint)
        return fail("compare: the folders hold episodes of different datasets: " + dirs[0].string() + " has " +
                    describe_dataset(a) + ", " + dirs[1].string() + " has " + describe_dataset(b));
    }
    const PairedComparison c = compare_paired(records[0], records[1], seed, resamples);
    if (c.overall.n == 0) return fail("compare: the two folders have no episode in common");
    const std::string md = paired_comparison_markdown(c, dirs[0].string(), dirs[1].string(), oracles[0], oracles[1]);
    std::cout << md;
    if (!out.empty()) {
      std::ofstream f(out);
      if (!(f << md)) return fail("compare: cannot write " + out);
    }
  } catch (const Error& e) {
    return fail(std::string("compare: ") + e.what());
  }
  return 0;
}

}  // namespace qnav::cli

// qnav table CONFIG...: `qnav eval` for each config, then one table of their summaries beside
// the paper's numbers (docs/tables.md).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>

#include "commands.hpp"
#include "qnav/config/config.hpp"
#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/evaluation/paper_tables.hpp"
#include "qnav/evaluation/results_folder.hpp"
#include "qnav/evaluation/results_table.hpp"

namespace fs = std::filesystem;

namespace qnav::cli {

void help_table() {
  std::cout << "usage: qnav table CONFIG [CONFIG ...] [--out DIR] [--name NAME] [--no-run] [--paper FILE]\n"
               "                  [key.path=value ...]\n\n"
               "Runs 'qnav eval CONFIG' for each config in turn (the same results folder, eval.out or\n"
               "results/<config file name>, so finished episodes are resumed, not run again), then reads\n"
               "each folder's summary.json and writes DIR/table.md and DIR/table.csv: one row per config,\n"
               "SR / SPL / CFR for easy, medium, hard and overall with their 95% intervals, the episode\n"
               "counts and, beside ours, the paper's numbers for the row the config implements ('—' for a\n"
               "config the paper does not have). Rows of configs whose stages read ground truth are\n"
               "marked ORACLE, with the stages in a footnote. Overrides apply to every config.\n\n"
               "  --out DIR     the table's folder (default results/tables/NAME)\n"
               "  --name NAME   the table's name (default table)\n"
               "  --no-run      run nothing: read the results folders as they are (each must hold a\n"
               "                summary.json made with the config as it composes now)\n"
               "  --paper FILE  the paper's numbers and which config implements which row (default:\n"
               "                data/paper_tables.yaml of the source tree)\n\n"
               "  qnav table configs/methods/ours.yaml configs/baselines/fuel.yaml configs/ablations/*.yaml --name table2\n";
}

namespace {

struct Row {
  std::string file;       // as given
  fs::path resolved;      // the file Config::load read (it may come from the config search path)
  fs::path results;       // its eval results folder
  std::string config_yaml;
};

void write_file(const fs::path& file, const std::string& text) {
  std::ofstream f(file);
  f << text;
  if (!f) throw Error(file.string() + ": cannot write");
}

// The folder was made by this config (outside eval:, as a resume requires); otherwise its
// numbers would stand in the table under a config that did not produce them.
std::string stale_message(const Row& r) {
  const fs::path stored = r.results / "config.yaml";
  if (!fs::is_regular_file(stored))
    return stored.string() + ": missing, so nothing says which config made these results";
  if (result_identity(read_text_file(stored)) != result_identity(r.config_yaml))
    return r.results.string() + ": holds results of a different config than " + r.file +
           " composes now (compare its config.yaml); rerun without --no-run into a fresh folder (move this one "
           "away, or set eval.out)";
  return "";
}

}  // namespace

int run_table(const Args& args) {
  std::string out, name = "table", paper_file = QNAV_PAPER_TABLES;
  bool no_run = false;
  std::vector<std::string> files, overrides;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--out" || a == "--name" || a == "--paper") {
      if (i + 1 >= args.size()) return usage_error("table: " + a + " needs a value", help_table);
      (a == "--out" ? out : a == "--name" ? name : paper_file) = args[++i];
    } else if (a == "--no-run") {
      no_run = true;
    } else if (a.rfind("--", 0) == 0) {
      return usage_error("table: unknown option " + a, help_table);
    } else {
      (a.find('=') != std::string::npos ? overrides : files).push_back(a);
    }
  }
  if (files.empty()) return usage_error("table: no config given", help_table);
  if (name.empty() || name.find('/') != std::string::npos)
    return usage_error("table: --name '" + name + "' must be a non-empty name without '/'", help_table);
  if (out.empty()) out = (fs::path("results") / "tables" / name).string();

  // Everything that can be refused is refused before the first episode runs: a missing or bad
  // config, the paper file, two configs sharing a results folder.
  const PaperTables paper = read_paper_tables(paper_file);
  std::vector<Row> rows;
  std::set<fs::path> folders;
  for (const auto& file : files) {
    const Config config = Config::load(file, overrides);
    const Settings settings = Settings::from_config(config);
    Row r{file, config.files().empty() ? fs::path(file) : fs::path(config.files().back()),
          eval_results_folder(file, settings), config.to_yaml()};
    if (!folders.insert(fs::absolute(r.results).lexically_normal()).second)
      return fail(file + ": its results folder " + r.results.string() +
                  " is another config's too (the same file name, or one eval.out for all); give each config "
                  "its own eval.out, or put {config} in it (eval.out=results/NAME/{config})");
    rows.push_back(std::move(r));
  }

  if (!no_run) {
    for (size_t i = 0; i < rows.size(); ++i) {
      std::cout << "== qnav eval " << rows[i].file << " (" << i + 1 << " of " << rows.size() << ")\n" << std::flush;
      Args eval_args{rows[i].file};
      eval_args.insert(eval_args.end(), overrides.begin(), overrides.end());
      int rc = 1;
      try {
        rc = run_eval(eval_args);
      } catch (const std::exception& e) {
        rc = fail(e.what());  // eval's own message first, then which config stopped the table
      }
      if (rc != 0)
        return fail("qnav eval " + rows[i].file + " did not finish (exit code " + std::to_string(rc) +
                    "), so no table was written; rerun the same command to resume");
      std::cout << "\n";
    }
  }

  // Every folder that cannot be tabled is named at once, so one rerun fixes them all.
  std::vector<TableEntry> entries;
  std::string problems;
  for (const auto& r : rows) {
    TableEntry e;
    e.label = fs::path(r.file).stem().string();
    e.config = r.file;
    e.results = r.results;
    try {
      e.summary = read_summary(r.results);
    } catch (const Error& err) {
      problems += std::string("\n  ") + err.what() + "; run 'qnav eval " + r.file + "' (or 'qnav table' without --no-run)";
      continue;
    }
    if (const std::string why = stale_message(r); !why.empty()) {
      problems += "\n  " + why;
      continue;
    }
    if (const PaperRow* p = paper.row_for(r.resolved)) e.paper = *p;
    entries.push_back(std::move(e));
  }
  if (!problems.empty()) return fail("cannot tabulate:" + problems);

  const std::string md = results_table_markdown(entries, "qnav table " + name, paper);
  fs::create_directories(out);
  write_file(fs::path(out) / "table.md", md);
  write_file(fs::path(out) / "table.csv", results_table_csv(entries));
  std::cout << md << "\ntable: " << out << "/table.md, " << out << "/table.csv\n";
  return 0;
}

}  // namespace qnav::cli

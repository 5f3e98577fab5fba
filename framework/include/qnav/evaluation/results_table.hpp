#pragma once
// One table of several configs' results, with the paper's numbers beside ours: what
// `qnav table` writes as table.md and table.csv (docs/tables.md).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "qnav/evaluation/metrics.hpp"
#include "qnav/evaluation/paper_tables.hpp"

namespace qnav {

struct TableEntry {
  std::string label;                // the row's name: the config file's stem
  std::string config;               // the config file as given
  std::filesystem::path results;    // its results folder
  Summary summary;                  // read from results/summary.json
  std::optional<PaperRow> paper;    // the paper row the config implements, if any
};

// A Markdown table, one row per entry: SR / SPL / CFR for easy, medium, hard and overall, each
// "0.70 [0.52, 0.83]" (ours with its 95% interval) then " / 0.88" (the paper; "—" where the
// paper has no row for the config; the paper gives no overall figures, so overall cells hold
// ours alone), the episode counts, the paper row's name. A row whose summary names oracle
// stages is marked ORACLE with a footnote listing them. Above: what the cells mean, the paper's
// title and setting (from `paper`); below: each row's config and results folder.
std::string results_table_markdown(const std::vector<TableEntry>& entries, const std::string& title,
                                   const PaperTables& paper);

// The same as CSV, one line per entry: config, config_file, results, paper_table, paper_method,
// n, n_easy, n_medium, n_hard, then per split (easy, medium, hard, overall) and metric (SR, SPL,
// CFR) <split>_<metric>, <split>_<metric>_lo, <split>_<metric>_hi and, but for overall,
// <split>_<metric>_paper, and last `oracles` ("pipeline.detector (simulated); ..."). A missing
// value (no paper row, a split without episodes) is an empty field, so readers see NaN.
std::string results_table_csv(const std::vector<TableEntry>& entries);

}  // namespace qnav

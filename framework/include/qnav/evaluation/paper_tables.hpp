#pragma once
// The paper's published results (data/paper_tables.yaml): SR / SPL / CFR per difficulty for
// each row of its tables, and the configs of this repository that implement a row, so that
// `qnav table` prints the paper's numbers beside ours (docs/tables.md).
#include <filesystem>
#include <string>
#include <vector>

#include "qnav/types/episode.hpp"

namespace qnav {

struct PaperMetrics {
  double sr = 0.0, spl = 0.0, cfr = 0.0;
};

struct PaperRow {
  std::string table;   // "Table I", as the paper numbers it
  std::string method;  // "FUEL", as the paper names the row
  PaperMetrics easy, medium, hard;  // the paper reports no overall figures
  // Paths from the repository root ("configs/baselines/fuel.yaml") of the configs that
  // implement the row; empty when none does.
  std::vector<std::string> configs;
  const PaperMetrics& of(Difficulty d) const { return d == Difficulty::easy ? easy : d == Difficulty::medium ? medium : hard; }
  std::string label() const { return table + ": " + method; }
};

struct PaperTables {
  std::string paper;    // the paper's title, which every table citing these numbers names
  std::string setting;  // where its numbers come from, in a few words ("" when not given)
  std::vector<PaperRow> rows;
  // The row one of whose configs `config_file` is: the file's absolute, normalised path ends
  // with the entry's path components, so "configs/baselines/fuel.yaml" matches the file however
  // it was named on the command line (relative, absolute, found on the config search path).
  // nullptr when no row names it.
  const PaperRow* row_for(const std::filesystem::path& config_file) const;
};

// Parses the YAML of data/paper_tables.yaml. Throws Error naming `source`, the line and the key
// for anything else: an unknown key, a missing or non-numeric metric, a rate outside [0, 1], a
// config path that is absolute or climbs with "..", a config named by two rows.
PaperTables parse_paper_tables(const std::string& yaml_text, const std::string& source);
// The same for a file; Error naming it when it cannot be read.
PaperTables read_paper_tables(const std::filesystem::path& file);

}  // namespace qnav

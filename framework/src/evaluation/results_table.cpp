#include "qnav/evaluation/results_table.hpp"

#include <cstdio>
#include <iterator>
#include <map>
#include <sstream>

namespace qnav {

namespace {

const char* const kDash = "—";

struct Split {
  const char* name;
  const SplitMetrics& (*of)(const Summary&);
  bool in_paper;  // the paper reports easy, medium and hard only
  Difficulty difficulty;
};

const Split kSplits[] = {
    {"easy", [](const Summary& s) -> const SplitMetrics& { return s.easy; }, true, Difficulty::easy},
    {"medium", [](const Summary& s) -> const SplitMetrics& { return s.medium; }, true, Difficulty::medium},
    {"hard", [](const Summary& s) -> const SplitMetrics& { return s.hard; }, true, Difficulty::hard},
    {"overall", [](const Summary& s) -> const SplitMetrics& { return s.overall; }, false, Difficulty::easy},
};

struct Metric {
  const char* name;
  double SplitMetrics::*value;
  Interval SplitMetrics::*interval;
  double PaperMetrics::*paper;
};

const Metric kMetrics[] = {
    {"SR", &SplitMetrics::sr, &SplitMetrics::sr_ci, &PaperMetrics::sr},
    {"SPL", &SplitMetrics::spl, &SplitMetrics::spl_ci, &PaperMetrics::spl},
    {"CFR", &SplitMetrics::cfr, &SplitMetrics::cfr_ci, &PaperMetrics::cfr},
};

std::string format(const char* pattern, double a, double b = 0, double c = 0) {
  char buf[96];
  std::snprintf(buf, sizeof buf, pattern, a, b, c);
  return buf;
}

// A table cell must not end the row early.
std::string cell(const std::string& text) {
  std::string out;
  for (const char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

// RFC 4180: quote a field holding a comma, a quote or a line break.
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string oracle_list(const std::vector<OracleStage>& oracles) {
  std::string out;
  for (const auto& o : oracles) out += (out.empty() ? "" : "; ") + o.key_path + " (" + o.type + ")";
  return out;
}

std::string counts(const Summary& s) {
  return std::to_string(s.overall.n) + " (" + std::to_string(s.easy.n) + "/" + std::to_string(s.medium.n) + "/" +
         std::to_string(s.hard.n) + ")";
}

}  // namespace

std::string results_table_markdown(const std::vector<TableEntry>& entries, const std::string& title,
                                   const PaperTables& paper) {
  std::ostringstream os;
  os << "# " << title << "\n\n"
     << "Cells: ours [95% interval] / the paper's number; " << kDash
     << " where there is none. Ours: this repository's\n"
        "benchmark; intervals: Wilson for SR and CFR, normal approximation of the mean for SPL.\n"
        "Paper: *"
     << paper.paper << "*,\nthe table and row named in \"paper row\""
     << (paper.setting.empty() ? "" : " (" + paper.setting + ")") << ".\nn: episodes overall (easy/medium/hard).\n\n";
  os << "| config | paper row | n |";
  for (const auto& s : kSplits)
    for (const auto& m : kMetrics) os << " " << s.name << " " << m.name << " |";
  os << "\n|---|---|---|";
  for (size_t i = 0; i < std::size(kSplits) * std::size(kMetrics); ++i) os << "---|";
  os << "\n";
  // Rows with the same oracle stages share a footnote, numbered in order of first use.
  std::map<std::string, int> footnotes;
  std::vector<std::string> footnote_text;
  for (const auto& e : entries) {
    std::string label = cell(e.label);
    if (!e.summary.oracles.empty()) {
      const std::string line = oracle_line(e.summary.oracles);
      auto it = footnotes.find(line);
      if (it == footnotes.end()) {
        it = footnotes.emplace(line, static_cast<int>(footnotes.size()) + 1).first;
        footnote_text.push_back(line);
      }
      label += " **ORACLE**[^" + std::to_string(it->second) + "]";
    }
    os << "| " << label << " | " << (e.paper ? cell(e.paper->label()) : kDash) << " | " << counts(e.summary) << " |";
    for (const auto& s : kSplits) {
      const SplitMetrics& m = s.of(e.summary);
      for (const auto& metric : kMetrics) {
        const Interval ci = m.*(metric.interval);
        // A split without episodes has no rate, not a rate of zero.
        std::string text = m.n > 0 ? format("%.2f [%.2f, %.2f]", m.*(metric.value), ci.lo, ci.hi) : kDash;
        if (s.in_paper) text += " / " + (e.paper ? format("%.2f", e.paper->of(s.difficulty).*(metric.paper)) : kDash);
        os << " " << text << " |";
      }
    }
    os << "\n";
  }
  if (!footnote_text.empty()) {
    os << "\n";
    for (size_t i = 0; i < footnote_text.size(); ++i) os << "[^" << i + 1 << "]: " << footnote_text[i] << ".\n";
  }
  os << "\n## Rows\n\n";
  for (const auto& e : entries)
    os << "- " << e.label << ": `" << e.config << "`, results `" << (e.results / "summary.json").string() << "`"
       << (e.paper ? ", paper " + e.paper->label() : std::string(", not in the paper")) << "\n";
  return os.str();
}

std::string results_table_csv(const std::vector<TableEntry>& entries) {
  std::ostringstream os;
  os << "config,config_file,results,paper_table,paper_method,n,n_easy,n_medium,n_hard";
  for (const auto& s : kSplits)
    for (const auto& m : kMetrics) {
      const std::string c = std::string(s.name) + "_" + m.name;
      os << "," << c << "," << c << "_lo," << c << "_hi" << (s.in_paper ? "," + c + "_paper" : "");
    }
  os << ",oracles\n";
  for (const auto& e : entries) {
    const Summary& sum = e.summary;
    os << csv_field(e.label) << "," << csv_field(e.config) << "," << csv_field(e.results.string()) << ","
       << csv_field(e.paper ? e.paper->table : "") << "," << csv_field(e.paper ? e.paper->method : "") << ","
       << sum.overall.n << "," << sum.easy.n << "," << sum.medium.n << "," << sum.hard.n;
    for (const auto& s : kSplits) {
      const SplitMetrics& m = s.of(sum);
      for (const auto& metric : kMetrics) {
        const Interval ci = m.*(metric.interval);
        if (m.n > 0) os << "," << format("%.4f,%.4f,%.4f", m.*(metric.value), ci.lo, ci.hi);
        else os << ",,,";
        if (s.in_paper) os << "," << (e.paper ? format("%.2f", e.paper->of(s.difficulty).*(metric.paper)) : "");
      }
    }
    os << "," << csv_field(oracle_list(sum.oracles)) << "\n";
  }
  return os.str();
}

}  // namespace qnav

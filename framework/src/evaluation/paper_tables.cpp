#include "qnav/evaluation/paper_tables.hpp"

#include <algorithm>
#include <map>
#include <yaml-cpp/yaml.h>

#include "qnav/error.hpp"
#include "qnav/evaluation/results_folder.hpp"

namespace fs = std::filesystem;

namespace qnav {

namespace {

// "file:LINE: key": every message says where in the file the bad value is.
std::string at(const std::string& source, const YAML::Node& node, const std::string& key) {
  const auto mark = node.Mark();
  return source + (mark.is_null() ? "" : ":" + std::to_string(mark.line + 1)) + ": " + key;
}

// The file is hand-written from the paper; a misspelt key would silently drop a number, so
// every key must be one of those listed.
void only_keys(const std::string& source, const YAML::Node& map, const std::string& where,
               const std::vector<std::string>& allowed) {
  if (!map.IsMap()) throw Error(at(source, map, where) + ": not a map");
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == key;
    if (ok) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    throw Error(at(source, kv.first, where.empty() ? key : where + "." + key) + ": unknown key; valid keys: " + list);
  }
}

std::string text(const std::string& source, const YAML::Node& map, const std::string& key, const std::string& where) {
  const YAML::Node v = map[key];
  const std::string path = where.empty() ? key : where + "." + key;
  if (!v) throw Error(at(source, map, path) + ": missing");
  if (!v.IsScalar() || v.Scalar().empty()) throw Error(at(source, v, path) + ": not a non-empty string");
  return v.Scalar();
}

double rate(const std::string& source, const YAML::Node& map, const std::string& key, const std::string& where) {
  const YAML::Node v = map[key];
  const std::string path = where + "." + key;
  if (!v) throw Error(at(source, map, path) + ": missing");
  double x = 0.0;
  if (!v.IsScalar() || !YAML::convert<double>::decode(v, x)) throw Error(at(source, v, path) + ": not a number");
  if (x < 0.0 || x > 1.0) throw Error(at(source, v, path) + ": " + v.Scalar() + " is not a rate in [0, 1]");
  return x;
}

PaperMetrics metrics(const std::string& source, const YAML::Node& row, const char* difficulty, const std::string& where) {
  const YAML::Node m = row[difficulty];
  const std::string path = where + "." + difficulty;
  if (!m) throw Error(at(source, row, path) + ": missing");
  only_keys(source, m, path, {"SR", "SPL", "CFR"});
  return {rate(source, m, "SR", path), rate(source, m, "SPL", path), rate(source, m, "CFR", path)};
}

// An entry is a path from the repository root; an absolute path or one with ".." would match
// nothing or the wrong file.
std::string config_entry(const std::string& source, const YAML::Node& v, const std::string& where) {
  if (!v.IsScalar() || v.Scalar().empty()) throw Error(at(source, v, where) + ": not a path");
  const fs::path p = fs::path(v.Scalar()).lexically_normal();
  if (p.is_absolute()) throw Error(at(source, v, where) + ": '" + v.Scalar() + "' is absolute; give the path from the repository root");
  for (const auto& part : p)
    if (part == "..") throw Error(at(source, v, where) + ": '" + v.Scalar() + "' leaves the repository root");
  return p.generic_string();
}

}  // namespace

PaperTables parse_paper_tables(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw Error(source + ":" + std::to_string(e.mark.line + 1) + ": not YAML (" + e.msg + ")");
  }
  if (!root.IsMap()) throw Error(source + ": not a map with 'paper', 'setting' and 'tables'");
  only_keys(source, root, "", {"paper", "setting", "tables"});
  PaperTables out;
  out.paper = text(source, root, "paper", "");
  if (root["setting"]) out.setting = text(source, root, "setting", "");
  const YAML::Node tables = root["tables"];
  if (!tables || !tables.IsSequence()) throw Error(at(source, tables ? tables : root, "tables") + ": not a list");
  std::map<std::string, std::string> owner;  // config entry -> the row that names it
  for (size_t t = 0; t < tables.size(); ++t) {
    const YAML::Node table = tables[t];
    const std::string tw = "tables[" + std::to_string(t) + "]";
    only_keys(source, table, tw, {"table", "caption", "rows"});
    const std::string name = text(source, table, "table", tw);
    const YAML::Node rows = table["rows"];
    if (!rows || !rows.IsSequence()) throw Error(at(source, rows ? rows : table, tw + ".rows") + ": not a list");
    for (size_t r = 0; r < rows.size(); ++r) {
      const YAML::Node row = rows[r];
      const std::string rw = tw + ".rows[" + std::to_string(r) + "]";
      only_keys(source, row, rw, {"method", "configs", "easy", "medium", "hard"});
      PaperRow p;
      p.table = name;
      p.method = text(source, row, "method", rw);
      p.easy = metrics(source, row, "easy", rw);
      p.medium = metrics(source, row, "medium", rw);
      p.hard = metrics(source, row, "hard", rw);
      if (const YAML::Node configs = row["configs"]) {
        if (!configs.IsSequence()) throw Error(at(source, configs, rw + ".configs") + ": not a list of paths");
        for (size_t c = 0; c < configs.size(); ++c) {
          const std::string entry = config_entry(source, configs[c], rw + ".configs[" + std::to_string(c) + "]");
          const auto [it, fresh] = owner.emplace(entry, p.label());
          // One config, one row: otherwise which of the paper's numbers stand beside it is a guess.
          if (!fresh)
            throw Error(at(source, configs[c], rw + ".configs") + ": " + entry + " is already the config of '" +
                        it->second + "'; a config implements one row");
          p.configs.push_back(entry);
        }
      }
      out.rows.push_back(std::move(p));
    }
  }
  return out;
}

PaperTables read_paper_tables(const fs::path& file) {
  if (!fs::is_regular_file(file)) throw Error(file.string() + ": paper tables not found");
  return parse_paper_tables(read_text_file(file), file.string());
}

const PaperRow* PaperTables::row_for(const fs::path& config_file) const {
  const fs::path given = fs::absolute(config_file).lexically_normal();
  const std::vector<fs::path> parts(given.begin(), given.end());
  for (const auto& row : rows)
    for (const auto& entry : row.configs) {
      const fs::path entry_path(entry);
      const std::vector<fs::path> tail(entry_path.begin(), entry_path.end());
      if (tail.size() > parts.size()) continue;
      if (std::equal(tail.rbegin(), tail.rend(), parts.rbegin())) return &row;
    }
  return nullptr;
}

}  // namespace qnav

// `qnav table`'s pieces on fixtures the test writes: summary.json read back, the paper's numbers
// (data/paper_tables.yaml and hand-written files), and the Markdown and CSV tables.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "qnav/error.hpp"
#include "qnav/evaluation/paper_tables.hpp"
#include "qnav/evaluation/results_folder.hpp"
#include "qnav/evaluation/results_table.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using namespace qnav;
using qnav::test::TempDir;

namespace {

EpisodeRecord rec(Difficulty d, bool success, bool collided, double spl) {
  EpisodeRecord r;
  r.difficulty = d;
  r.success = success;
  r.collided = collided;
  r.termination = collided ? Termination::collision : success ? Termination::stopped : Termination::step_limit;
  r.spl = spl;
  return r;
}

// 7 easy (5 successes, 1 collision), 4 medium (1 success, 2 collisions), 2 hard (no success).
Summary fixture_summary() {
  std::vector<EpisodeRecord> rs;
  for (int i = 0; i < 5; ++i) rs.push_back(rec(Difficulty::easy, true, false, 0.4 + 0.1 * i));
  rs.push_back(rec(Difficulty::easy, false, true, 0));
  rs.push_back(rec(Difficulty::easy, false, false, 0));
  rs.push_back(rec(Difficulty::medium, true, false, 0.5));
  rs.push_back(rec(Difficulty::medium, false, true, 0));
  rs.push_back(rec(Difficulty::medium, false, true, 0));
  rs.push_back(rec(Difficulty::medium, false, false, 0));
  rs.push_back(rec(Difficulty::hard, false, false, 0));
  rs.push_back(rec(Difficulty::hard, false, true, 0));
  return summarize(rs);
}

// Writes summary.json into dir as `qnav eval` does and reads it back as `qnav table` does.
Summary written_and_read(const TempDir& d, const std::string& folder, const Summary& s) {
  d.write(folder + "/summary.json", summary_json(s));
  return read_summary(d.path() / folder);
}

std::string ci(const SplitMetrics& m, double SplitMetrics::*v, Interval SplitMetrics::*i) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f [%.2f, %.2f]", m.*v, (m.*i).lo, (m.*i).hi);
  return buf;
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out(1);
  for (const char c : text) {
    if (c == sep) out.emplace_back();
    else out.back().push_back(c);
  }
  return out;
}

// The Markdown row that starts with "| label" (first match), or "".
std::string md_row(const std::string& md, const std::string& label) {
  const size_t at = md.find("\n| " + label);
  if (at == std::string::npos) return "";
  return md.substr(at + 1, md.find('\n', at + 1) - at - 1);
}

// Cells of a Markdown row, trimmed, without the empty ones outside the first and last '|'.
std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out = split(row, '|');
  out.erase(out.begin());
  out.pop_back();
  for (auto& c : out) c = c.substr(1, c.size() - 2);
  return out;
}

const char* const kPaperFixture = R"(paper: A Test Paper
setting: somewhere else
tables:
  - table: Table I
    caption: Comparative study results.
    rows:
      - method: FUEL
        configs: [configs/baselines/fuel.yaml]
        easy: {SR: 0.85, SPL: 0.43, CFR: 0.20}
        medium: {SR: 0.53, SPL: 0.16, CFR: 0.28}
        hard: {SR: 0.39, SPL: 0.05, CFR: 0.44}
      - method: IEVE
        easy: {SR: 0.85, SPL: 0.53, CFR: 0.36}
        medium: {SR: 0.51, SPL: 0.29, CFR: 0.46}
        hard: {SR: 0.44, SPL: 0.21, CFR: 0.45}
)";

TEST(ResultsTable, SummaryJsonReadsBackWhatEvalWrote) {
  TempDir d;
  Summary s = fixture_summary();
  s.oracles = {{"pipeline.detector", "simulated"}, {"pipeline.stop_criterion", "oracle_success"}};
  const Summary r = written_and_read(d, "results/x", s);
  const std::pair<const SplitMetrics*, const SplitMetrics*> pairs[] = {
      {&s.easy, &r.easy}, {&s.medium, &r.medium}, {&s.hard, &r.hard}, {&s.overall, &r.overall}};
  for (const auto& [a, b] : pairs) {
    EXPECT_EQ(a->n, b->n);
    EXPECT_EQ(a->successes, b->successes);
    EXPECT_EQ(a->failures, b->failures);
    EXPECT_EQ(a->collision_failures, b->collision_failures);
    EXPECT_DOUBLE_EQ(a->sr, b->sr);
    EXPECT_DOUBLE_EQ(a->spl, b->spl);
    EXPECT_DOUBLE_EQ(a->cfr, b->cfr);
    EXPECT_DOUBLE_EQ(a->sr_ci.lo, b->sr_ci.lo);
    EXPECT_DOUBLE_EQ(a->sr_ci.hi, b->sr_ci.hi);
    EXPECT_DOUBLE_EQ(a->spl_ci.hi, b->spl_ci.hi);
    EXPECT_DOUBLE_EQ(a->cfr_ci.hi, b->cfr_ci.hi);
  }
  EXPECT_EQ(r.easy.n, 7);
  EXPECT_EQ(r.medium.collision_failures, 2);
  ASSERT_EQ(r.oracles.size(), 2u);
  EXPECT_EQ(r.oracles[1].key_path, "pipeline.stop_criterion");
  EXPECT_EQ(r.oracles[1].type, "oracle_success");
  EXPECT_FALSE(r.has_memory);
  // Summary markdown from what was read is what eval printed.
  EXPECT_EQ(summary_markdown(r, "t"), summary_markdown(s, "t"));
}

TEST(ResultsTable, UnreadableSummariesNameTheFileAndWhatIsWrong) {
  TempDir d;
  auto message = [&](const std::string& folder) {
    try {
      read_summary(d.path() / folder);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("nowhere"), (d.path() / "nowhere").string() + ": no such results folder");
  fs::create_directories(d.path() / "empty");
  EXPECT_NE(message("empty").find((d.path() / "empty" / "summary.json").string() + ": missing"), std::string::npos);
  d.write("torn/summary.json", "{\"overall\": {\"n\": 3,");
  EXPECT_NE(message("torn").find("torn/summary.json: not JSON"), std::string::npos) << message("torn");
  auto without = [](const char* key) {
    nlohmann::json j = nlohmann::json::parse(summary_json(fixture_summary()));
    j.erase(key);
    return j.dump();
  };
  d.write("partial/summary.json", without("hard"));
  EXPECT_NE(message("partial").find("partial/summary.json: hard: missing"), std::string::npos) << message("partial");
  d.write("empty_splits/summary.json", "{\"overall\": {}, \"easy\": {}, \"medium\": {}, \"hard\": {}}");
  EXPECT_NE(message("empty_splits").find("empty_splits/summary.json: overall.n: missing"), std::string::npos)
      << message("empty_splits");
  // A summary without the oracle list could hide an oracle run: refused, not read as "none".
  d.write("no_list/summary.json", without("oracles"));
  EXPECT_NE(message("no_list").find("no_list/summary.json: oracles: missing"), std::string::npos) << message("no_list");
}

TEST(ResultsTable, TheRepositorysPaperTablesHoldThePapersNumbers) {
  const PaperTables p = read_paper_tables(fs::path(QNAV_SOURCE_DIR) / "data" / "paper_tables.yaml");
  EXPECT_NE(p.paper.find("Flying to Image-Specified Objects"), std::string::npos);
  int table1 = 0, table2 = 0;
  for (const auto& r : p.rows) (r.table == "Table I" ? table1 : table2) += 1;
  EXPECT_EQ(table1, 7);
  EXPECT_EQ(table2, 6);
  // Spot checks against the paper's Tables I and II, one per column kind.
  const PaperRow* fuel = p.row_for("configs/baselines/fuel.yaml");
  ASSERT_NE(fuel, nullptr);
  EXPECT_EQ(fuel->label(), "Table I: FUEL");
  EXPECT_DOUBLE_EQ(fuel->easy.sr, 0.85);
  EXPECT_DOUBLE_EQ(fuel->medium.spl, 0.16);
  EXPECT_DOUBLE_EQ(fuel->hard.cfr, 0.44);
  const PaperRow* ours = p.row_for("configs/methods/ours.yaml");
  ASSERT_NE(ours, nullptr);
  EXPECT_EQ(ours->label(), "Table I: Ours (full)");
  EXPECT_DOUBLE_EQ(ours->medium.sr, 0.69);
  EXPECT_DOUBLE_EQ(ours->hard.spl, 0.31);
  const std::pair<const char*, const char*> ablations[] = {
      {"no_obj_obs_fusion", "w/o Obj-to-Obs Feature Fusion"},
      {"closed_set_detector", "YOLOE → Mask R-CNN"},
      {"no_shortcut", "w/o Shortcut Nodes"},
      {"no_viewpoint_generation", "w/o Viewpoint Generation"},
      {"no_trajectory_planner", "w/o Trajectory Planner"}};
  for (const auto& [stem, method] : ablations) {
    const PaperRow* r = p.row_for(std::string("configs/ablations/") + stem + ".yaml");
    ASSERT_NE(r, nullptr) << stem;
    EXPECT_EQ(r->table, "Table II") << stem;
    EXPECT_EQ(r->method, method) << stem;
  }
  EXPECT_DOUBLE_EQ(p.row_for("configs/ablations/no_trajectory_planner.yaml")->hard.cfr, 0.89);
  EXPECT_DOUBLE_EQ(p.row_for("configs/ablations/no_obj_obs_fusion.yaml")->easy.sr, 0.54);
  // The hand-written selection rule is ours alone.
  EXPECT_EQ(p.row_for("configs/methods/ours_greedy.yaml"), nullptr);
}

TEST(ResultsTable, PaperRowsMatchConfigsByTheirTrailingPath) {
  const PaperTables p = parse_paper_tables(kPaperFixture, "fixture.yaml");
  EXPECT_EQ(p.paper, "A Test Paper");
  EXPECT_EQ(p.setting, "somewhere else");
  ASSERT_EQ(p.rows.size(), 2u);
  EXPECT_TRUE(p.rows[1].configs.empty());
  EXPECT_NE(p.row_for("configs/baselines/fuel.yaml"), nullptr);
  EXPECT_NE(p.row_for("./configs/baselines/../baselines/fuel.yaml"), nullptr);
  EXPECT_NE(p.row_for("/elsewhere/checkout/configs/baselines/fuel.yaml"), nullptr);
  EXPECT_EQ(p.row_for("configs/baselines/fuel_tour.yaml"), nullptr);
  EXPECT_EQ(p.row_for("configs/selection/fuel.yaml"), nullptr);
  EXPECT_EQ(p.row_for("fuel.yaml"), nullptr);
}

TEST(ResultsTable, PaperTablesRefuseWhatWouldDropOrMisplaceANumber) {
  auto message = [](const std::string& yaml) {
    try {
      parse_paper_tables(yaml, "p.yaml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string good = kPaperFixture;
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  EXPECT_EQ(message(replaced("SPL: 0.43", "Spl: 0.43")),
            "p.yaml:9: tables[0].rows[0].easy.Spl: unknown key; valid keys: SR, SPL, CFR");
  EXPECT_NE(message(replaced("SR: 0.85, SPL: 0.43", "SPL: 0.43")).find("tables[0].rows[0].easy.SR: missing"),
            std::string::npos);
  EXPECT_EQ(message(replaced("CFR: 0.44", "CFR: 44")), "p.yaml:11: tables[0].rows[0].hard.CFR: 44 is not a rate in [0, 1]");
  EXPECT_NE(message(replaced("CFR: 0.44", "CFR: high")).find("hard.CFR: not a number"), std::string::npos);
  EXPECT_NE(message(replaced("[configs/baselines/fuel.yaml]", "[/abs/fuel.yaml]")).find("is absolute"),
            std::string::npos);
  EXPECT_NE(message(replaced("[configs/baselines/fuel.yaml]", "[../fuel.yaml]")).find("leaves the repository root"),
            std::string::npos);
  const std::string twice = replaced("      - method: IEVE\n", "      - method: IEVE\n        configs: [configs/baselines/fuel.yaml]\n");
  EXPECT_NE(message(twice).find("configs/baselines/fuel.yaml is already the config of 'Table I: FUEL'"),
            std::string::npos)
      << message(twice);
  EXPECT_NE(message(replaced("tables:", "tabels:")).find("p.yaml:3: tabels: unknown key"), std::string::npos)
      << message(replaced("tables:", "tabels:"));
}

struct Fixture {
  TempDir dir;
  PaperTables paper = parse_paper_tables(kPaperFixture, "fixture.yaml");
  std::vector<TableEntry> entries;
  Fixture() {
    Summary fuel = fixture_summary();
    fuel.oracles = {{"pipeline.detector", "simulated"}};
    Summary mine = fixture_summary();  // no oracle, no paper row
    Summary greedy = fixture_summary();
    greedy.oracles = {{"pipeline.detector", "simulated"}};  // the same oracles as fuel: one footnote
    Summary stop = fixture_summary();
    stop.oracles = {{"pipeline.stop_criterion", "oracle_success"}};
    // No hard episodes (eval.difficulties=[easy, medium]): its hard cells have no rate.
    std::vector<EpisodeRecord> rs = {rec(Difficulty::easy, true, false, 0.9), rec(Difficulty::medium, false, true, 0)};
    Summary no_hard = summarize(rs);
    auto add = [&](const std::string& label, const std::string& config, const Summary& s) {
      TableEntry e;
      e.label = label;
      e.config = config;
      e.results = "results/" + label;
      e.summary = written_and_read(dir, "results/" + label, s);
      if (const PaperRow* p = paper.row_for(config)) e.paper = *p;
      entries.push_back(e);
    };
    add("fuel", "configs/baselines/fuel.yaml", fuel);
    add("mine", "configs/methods/mine.yaml", mine);
    add("greedy", "configs/methods/greedy.yaml", greedy);
    add("stop", "configs/x/stop.yaml", stop);
    add("no_hard", "configs/x/no_hard.yaml", no_hard);
  }
};

TEST(ResultsTable, MarkdownPutsThePapersNumbersBesideOursAndMarksOracles) {
  Fixture f;
  const std::string md = results_table_markdown(f.entries, "qnav table t", f.paper);
  EXPECT_EQ(md.rfind("# qnav table t\n", 0), 0u) << md;
  EXPECT_NE(md.find("*A Test Paper*,\nthe table and row named in \"paper row\" (somewhere else)."), std::string::npos)
      << md;
  const std::vector<std::string> header = cells(md_row(md, "config"));
  ASSERT_EQ(header.size(), 15u) << md;
  EXPECT_EQ(header[1], "paper row");
  EXPECT_EQ(header[2], "n");
  EXPECT_EQ(header[3], "easy SR");
  EXPECT_EQ(header[8], "medium CFR");
  EXPECT_EQ(header[14], "overall CFR");

  const Summary& s = f.entries[0].summary;
  const std::vector<std::string> fuel = cells(md_row(md, "fuel"));
  ASSERT_EQ(fuel.size(), 15u) << md;
  EXPECT_EQ(fuel[0], "fuel **ORACLE**[^1]");
  EXPECT_EQ(fuel[1], "Table I: FUEL");
  EXPECT_EQ(fuel[2], "13 (7/4/2)");
  EXPECT_EQ(fuel[3], ci(s.easy, &SplitMetrics::sr, &SplitMetrics::sr_ci) + " / 0.85");
  EXPECT_EQ(fuel[4], ci(s.easy, &SplitMetrics::spl, &SplitMetrics::spl_ci) + " / 0.43");
  EXPECT_EQ(fuel[8], ci(s.medium, &SplitMetrics::cfr, &SplitMetrics::cfr_ci) + " / 0.28");
  EXPECT_EQ(fuel[11], ci(s.hard, &SplitMetrics::cfr, &SplitMetrics::cfr_ci) + " / 0.44");
  EXPECT_EQ(fuel[3].substr(0, 4), "0.71");  // 5 of 7: the fixture's numbers, not the paper's
  // The paper gives no overall figures: ours alone.
  EXPECT_EQ(fuel[12], ci(s.overall, &SplitMetrics::sr, &SplitMetrics::sr_ci));

  const std::vector<std::string> mine = cells(md_row(md, "mine"));
  ASSERT_EQ(mine.size(), 15u);
  EXPECT_EQ(mine[0], "mine");  // no oracle, no mark
  EXPECT_EQ(mine[1], "—");
  EXPECT_EQ(mine[3], ci(s.easy, &SplitMetrics::sr, &SplitMetrics::sr_ci) + " / —");
  EXPECT_EQ(mine[11], ci(s.hard, &SplitMetrics::cfr, &SplitMetrics::cfr_ci) + " / —");

  // One footnote per set of oracle stages, numbered in order of first use.
  EXPECT_EQ(cells(md_row(md, "greedy"))[0], "greedy **ORACLE**[^1]");
  EXPECT_EQ(cells(md_row(md, "stop"))[0], "stop **ORACLE**[^2]");
  EXPECT_NE(md.find("\n[^1]: ORACLE: pipeline.detector (simulated) reads simulator ground truth.\n"), std::string::npos)
      << md;
  EXPECT_NE(md.find("\n[^2]: ORACLE: pipeline.stop_criterion (oracle_success) reads simulator ground truth.\n"),
            std::string::npos);
  EXPECT_EQ(md.find("[^3]"), std::string::npos);

  const std::vector<std::string> no_hard = cells(md_row(md, "no_hard"));
  EXPECT_EQ(no_hard[2], "2 (1/1/0)");
  EXPECT_EQ(no_hard[9], "— / —");  // no hard episodes, no paper row
  EXPECT_EQ(no_hard[3].substr(0, 4), "1.00");

  EXPECT_NE(md.find("- fuel: `configs/baselines/fuel.yaml`, results `results/fuel/summary.json`, paper Table I: FUEL"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("- mine: `configs/methods/mine.yaml`, results `results/mine/summary.json`, not in the paper"),
            std::string::npos);
}

TEST(ResultsTable, CsvHasValueIntervalAndPaperColumns) {
  Fixture f;
  f.entries[1].config = "configs/odd, \"name\".yaml";  // a comma and quotes must not shift a column
  const std::string csv = results_table_csv(f.entries);
  std::vector<std::string> lines = split(csv, '\n');
  ASSERT_EQ(lines.back(), "");
  lines.pop_back();
  ASSERT_EQ(lines.size(), 1 + f.entries.size());
  const std::vector<std::string> header = split(lines[0], ',');
  // 9 leading columns, 3 (value, lo, hi) per split and metric, a paper column for easy, medium
  // and hard, and the oracles.
  ASSERT_EQ(header.size(), 9u + 4 * 3 * 3 + 3 * 3 + 1);
  auto column = [&](const std::string& name) {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    ADD_FAILURE() << "no column " << name;
    return size_t{0};
  };
  EXPECT_EQ(header[0], "config");
  EXPECT_EQ(header.back(), "oracles");
  EXPECT_EQ(column("overall_CFR_hi") + 1, header.size() - 1);
  for (const char* absent : {"overall_SR_paper", "overall_SPL_paper"})
    for (const auto& h : header) EXPECT_NE(h, absent);

  const std::vector<std::string> fuel = split(lines[1], ',');
  ASSERT_EQ(fuel.size(), header.size()) << lines[1];
  const Summary& s = f.entries[0].summary;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", s.easy.sr_ci.lo);
  EXPECT_EQ(fuel[column("easy_SR_lo")], buf);
  std::snprintf(buf, sizeof buf, "%.4f", s.medium.spl);
  EXPECT_EQ(fuel[column("medium_SPL")], buf);
  EXPECT_EQ(fuel[column("easy_SR_paper")], "0.85");
  EXPECT_EQ(fuel[column("hard_CFR_paper")], "0.44");
  EXPECT_EQ(fuel[column("paper_table")], "Table I");
  EXPECT_EQ(fuel[column("paper_method")], "FUEL");
  EXPECT_EQ(fuel[column("n")], "13");
  EXPECT_EQ(fuel[column("n_hard")], "2");
  EXPECT_EQ(fuel.back(), "pipeline.detector (simulated)");

  // The quoted config: the line starts with the label and the RFC 4180 quoted path.
  EXPECT_EQ(lines[2].rfind("mine,\"configs/odd, \"\"name\"\".yaml\",results/mine,,,13,", 0), 0u) << lines[2];
  const std::vector<std::string> mine = split(lines[2], ',');
  EXPECT_EQ(mine.size(), header.size() + 1);  // the quoted comma is the only extra split
  EXPECT_EQ(mine[column("easy_SR_paper") + 1], "");
  EXPECT_EQ(mine.back(), "");  // no oracles

  const std::vector<std::string> no_hard = split(lines[5], ',');
  ASSERT_EQ(no_hard.size(), header.size());
  EXPECT_EQ(no_hard[column("hard_SR")], "");  // no episodes: no value, not 0
  EXPECT_EQ(no_hard[column("hard_SR_lo")], "");
  EXPECT_EQ(no_hard[column("easy_SR")], "1.0000");
}

}  // namespace

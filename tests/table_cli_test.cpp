// `qnav table` through the binary, on configs and results folders the test writes: the table
// with the repository's paper numbers, the options, and the errors that name the file.
#include <gtest/gtest.h>

#include <vector>

#include "qnav/config/config.hpp"
#include "qnav/evaluation/metrics.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using qnav::test::read_file;
using qnav::test::run_command;
using qnav::test::TempDir;

namespace {

const std::string kCli = QNAV_CLI;

qnav::EpisodeRecord rec(qnav::Difficulty d, bool success, bool collided) {
  qnav::EpisodeRecord r;
  r.difficulty = d;
  r.success = success;
  r.collided = collided;
  r.termination = collided ? qnav::Termination::collision : success ? qnav::Termination::stopped : qnav::Termination::step_limit;
  r.spl = success ? 0.5 : 0.0;
  return r;
}

// A scratch project: configs under configs/, results under results/, qnav run from its root.
struct Project {
  TempDir dir;
  // Writes a config and the results folder `qnav eval` would leave for it: config.yaml (the
  // config as composed with `overrides`) and a summary of `successes` easy successes out of 4,
  // with the given oracle stages.
  fs::path add(const std::string& config, const std::string& text, const std::string& results, int successes,
               const std::vector<qnav::OracleStage>& oracles = {}, const std::vector<std::string>& overrides = {}) {
    const fs::path file = dir.write(config, text);
    const fs::path folder = dir.path() / results;
    fs::create_directories(folder);
    dir.write(results + "/config.yaml", qnav::Config::load(file, overrides).to_yaml());
    std::vector<qnav::EpisodeRecord> rs;
    for (int i = 0; i < 4; ++i) rs.push_back(rec(qnav::Difficulty::easy, i < successes, i == 3));
    rs.push_back(rec(qnav::Difficulty::medium, false, true));
    rs.push_back(rec(qnav::Difficulty::hard, true, false));
    qnav::Summary s = qnav::summarize(rs);
    s.oracles = oracles;
    dir.write(results + "/summary.json", qnav::summary_json(s));
    return folder;
  }
  qnav::test::CommandResult qnav(const std::string& args) const {
    return run_command("cd '" + dir.path().string() + "' && env -u QNAV_PLUGIN_PATH " + kCli + " " + args);
  }
};

// The Markdown row that starts with "| label", or "".
std::string md_row(const std::string& md, const std::string& label) {
  const size_t at = md.find("\n| " + label);
  if (at == std::string::npos) return "";
  return md.substr(at + 1, md.find('\n', at + 1) - at - 1);
}

TEST(TableCli, HelpAndUsage) {
  const auto h = run_command(kCli + " table --help");
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_EQ(h.output.rfind("usage: qnav table CONFIG", 0), 0u) << h.output;
  EXPECT_NE(h.output.find("--no-run"), std::string::npos);
  EXPECT_NE(run_command(kCli + " --help").output.find("  table "), std::string::npos);
  const auto none = run_command(kCli + " table");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.output.find("table: no config given"), std::string::npos) << none.output;
  const auto bad = run_command(kCli + " table configs/base.yaml --bogus");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("table: unknown option --bogus"), std::string::npos) << bad.output;
  EXPECT_EQ(run_command(kCli + " table configs/base.yaml --out").exit_code, 2);
}

TEST(TableCli, NoRunTabulatesTheResultsFoldersBesideThePapersNumbers) {
  Project p;
  p.add("configs/baselines/fuel.yaml", "seed: 1\n", "results/fuel", 3, {{"pipeline.detector", "simulated"}});
  p.add("configs/methods/mine.yaml", "seed: 2\n", "results/mine", 1);
  // eval.out in the config moves its results folder, as it does for `qnav eval`.
  p.add("configs/ablations/no_shortcut.yaml", "seed: 3\neval: {out: elsewhere/ns}\n", "elsewhere/ns", 2);
  const auto r = p.qnav("table --no-run configs/baselines/fuel.yaml configs/methods/mine.yaml "
                        "configs/ablations/no_shortcut.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path out = p.dir.path() / "results" / "tables" / "table";
  const std::string md = read_file(out / "table.md");
  ASSERT_FALSE(md.empty());
  EXPECT_NE(r.output.find(md), std::string::npos) << "the table is printed too";
  EXPECT_NE(md.find("Flying to Image-Specified Objects"), std::string::npos);

  // FUEL: 3 of 4 easy episodes against the paper's Table I 0.85, an ORACLE footnote.
  const std::string fuel = md_row(md, "fuel");
  EXPECT_EQ(fuel.rfind("| fuel **ORACLE**[^1] | Table I: FUEL | 6 (4/1/1) | 0.75 [", 0), 0u) << md;
  EXPECT_NE(fuel.find("] / 0.85 |"), std::string::npos) << fuel;
  EXPECT_NE(fuel.find("] / 0.44 |"), std::string::npos) << fuel;  // hard CFR
  EXPECT_NE(md.find("[^1]: ORACLE: pipeline.detector (simulated) reads simulator ground truth."), std::string::npos);
  // A config the paper does not have.
  const std::string mine = md_row(md, "mine");
  EXPECT_EQ(mine.rfind("| mine | — | 6 (4/1/1) | 0.25 [", 0), 0u) << md;
  EXPECT_NE(mine.find("] / — |"), std::string::npos);
  EXPECT_EQ(mine.find("ORACLE"), std::string::npos);
  // Table II, read from eval.out's folder.
  const std::string ns = md_row(md, "no_shortcut");
  EXPECT_EQ(ns.rfind("| no_shortcut | Table II: w/o Shortcut Nodes | 6 (4/1/1) | 0.50 [", 0), 0u) << md;
  EXPECT_NE(ns.find("] / 0.77 |"), std::string::npos) << ns;
  EXPECT_NE(md.find("results `elsewhere/ns/summary.json`"), std::string::npos) << md;

  const std::string csv = read_file(out / "table.csv");
  EXPECT_EQ(csv.rfind("config,config_file,results,paper_table,paper_method,n,n_easy,n_medium,n_hard,easy_SR,", 0), 0u);
  EXPECT_NE(csv.find("\nfuel,configs/baselines/fuel.yaml,results/fuel,Table I,FUEL,6,4,1,1,0.7500,"), std::string::npos)
      << csv;
  EXPECT_NE(csv.find("\nmine,configs/methods/mine.yaml,results/mine,,,6,4,1,1,0.2500,"), std::string::npos) << csv;

  // --name and --out; an override reaches the composition the folders are checked against.
  p.add("configs/methods/mine.yaml", "seed: 2\n", "results/mine", 1, {}, {"task.step_limit=7"});
  const auto stale = p.qnav("table --no-run configs/methods/mine.yaml --name t2");
  EXPECT_EQ(stale.exit_code, 1);
  EXPECT_NE(stale.output.find("results/mine: holds results of a different config than configs/methods/mine.yaml"),
            std::string::npos)
      << stale.output;
  const auto named = p.qnav("table --no-run configs/methods/mine.yaml task.step_limit=7 --name t2 --out custom/dir");
  ASSERT_EQ(named.exit_code, 0) << named.output;
  const std::string t2 = read_file(p.dir.path() / "custom" / "dir" / "table.md");
  EXPECT_EQ(t2.rfind("# qnav table t2\n", 0), 0u) << t2;
  EXPECT_FALSE(fs::exists(p.dir.path() / "results" / "tables" / "t2"));

  // {config} in eval.out: one override gives each config its own folder (a table on another
  // dataset beside the default one).
  p.add("configs/baselines/fuel.yaml", "seed: 1\n", "results/test90/fuel", 2, {}, {"eval.out=results/test90/{config}"});
  p.add("configs/methods/mine.yaml", "seed: 2\n", "results/test90/mine", 4, {}, {"eval.out=results/test90/{config}"});
  const auto moved = p.qnav("table --no-run configs/baselines/fuel.yaml configs/methods/mine.yaml "
                            "'eval.out=results/test90/{config}' --name t90");
  ASSERT_EQ(moved.exit_code, 0) << moved.output;
  const std::string t90 = read_file(p.dir.path() / "results" / "tables" / "t90" / "table.md");
  EXPECT_EQ(md_row(t90, "fuel").rfind("| fuel | Table I: FUEL | 6 (4/1/1) | 0.50 [", 0), 0u) << t90;
  EXPECT_EQ(md_row(t90, "mine").rfind("| mine | — | 6 (4/1/1) | 1.00 [", 0), 0u) << t90;
  EXPECT_NE(t90.find("results `results/test90/mine/summary.json`"), std::string::npos) << t90;
  // One eval.out without {config} for both is refused, and the message says what to do.
  const auto shared = p.qnav("table --no-run configs/baselines/fuel.yaml configs/methods/mine.yaml "
                             "eval.out=results/test90/all");
  EXPECT_EQ(shared.exit_code, 1);
  EXPECT_NE(shared.output.find("put {config} in it"), std::string::npos) << shared.output;
}

TEST(TableCli, MissingSummariesAndConfigsAreNamedAndNothingIsWritten) {
  Project p;
  p.add("configs/baselines/fuel.yaml", "seed: 1\n", "results/fuel", 3);
  const fs::path mine = p.add("configs/methods/mine.yaml", "seed: 2\n", "results/mine", 1);
  fs::remove(mine / "summary.json");
  p.dir.write("configs/methods/fresh.yaml", "seed: 4\n");  // never evaluated: no folder at all
  const auto r = p.qnav("table --no-run configs/baselines/fuel.yaml configs/methods/mine.yaml configs/methods/fresh.yaml");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("qnav: error: cannot tabulate:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("results/mine/summary.json: missing"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("run 'qnav eval configs/methods/mine.yaml'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("results/fresh: no such results folder"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("results/fuel"), std::string::npos) << "a good folder is not a problem";
  EXPECT_FALSE(fs::exists(p.dir.path() / "results" / "tables"));

  const auto missing = p.qnav("table --no-run configs/baselines/fuel.yaml configs/methods/nope.yaml");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("qnav: error: configs/methods/nope.yaml: config file not found"), std::string::npos)
      << missing.output;

  // Two configs named alike would share results/<name>: refused before anything runs.
  p.add("configs/other/fuel.yaml", "seed: 5\n", "results/other_fuel", 1);
  const auto same = p.qnav("table --no-run configs/baselines/fuel.yaml configs/other/fuel.yaml");
  EXPECT_EQ(same.exit_code, 1);
  EXPECT_NE(same.output.find("configs/other/fuel.yaml: its results folder results/fuel is another config's too"),
            std::string::npos)
      << same.output;

  const auto paper = p.qnav("table --no-run configs/baselines/fuel.yaml --paper nowhere.yaml");
  EXPECT_EQ(paper.exit_code, 1);
  EXPECT_NE(paper.output.find("nowhere.yaml: paper tables not found"), std::string::npos) << paper.output;
  EXPECT_FALSE(fs::exists(p.dir.path() / "results" / "tables"));
}

TEST(TableCli, WithoutNoRunEachConfigIsEvaluatedFirst) {
  // The folder holds a summary, but the config has no environment: `qnav eval` refuses it,
  // which shows the table ran eval instead of reading the folder, and wrote no table.
  Project p;
  p.add("configs/methods/mine.yaml", "seed: 2\n", "results/mine", 1);
  const auto r = p.qnav("table configs/methods/mine.yaml");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("== qnav eval configs/methods/mine.yaml (1 of 1)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("'qnav eval' needs an environment"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("qnav eval configs/methods/mine.yaml did not finish (exit code 1), so no table was written"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(p.dir.path() / "results" / "tables"));
}

}  // namespace

// `qnav train` end to end on a two-scene train split the test generates (the full method's
// config, tiny budgets): the output folder, curves with one row per iteration, a checkpoint
// the plugin can load, the same curves from the same seed, and a resumed run that continues
// after its last finished iteration instead of starting again.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "../test_util.hpp"

namespace qnav {
namespace {

namespace fs = std::filesystem;

std::string config_text(const fs::path& root) {
  return "defaults: [" + std::string(QNAV_SOURCE_DIR) +
         "/configs/methods/ours.yaml]\n"
         "dataset:\n  root: '" + root.string() +
         "'\n  episodes_per_difficulty: 2\n"
         "pipeline:\n  environment:\n    train_scenes: 2\n    scene_dir: ''\n";
}

const char* kTiny =
    " --dagger-iterations 1 --episodes-per-iteration 1 --ppo-episodes 1 --validation-episodes 1 --step-limit 3";

// curves.csv without its wall-time column (the last one).
std::vector<std::string> curve_rows(const fs::path& file) {
  std::istringstream in(test::read_file(file));
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) rows.push_back(line.substr(0, line.rfind(',')));
  return rows;
}

TEST(TrainPolicyCommand, WritesResumesAndRepeats) {
  test::TempDir scratch;
  const fs::path config = scratch.write("train.yaml", config_text(scratch.path()));
  const std::string qnav = std::string(QNAV_CLI) + " train " + config.string() + kTiny + " --validation-step-limit 3";
  const fs::path a = scratch.path() / "a", b = scratch.path() / "b";

  const auto first = test::run_command(qnav + " --ppo-iterations 1 --out " + a.string());
  ASSERT_EQ(first.exit_code, 0) << first.output;
  for (const char* f : {"gnn_pointer.pt", "iteration_1.pt", "iteration_2.pt", "iteration_2_adam.pt", "state.txt",
                        "samples.bin", "curves.csv", "learning_curve.png", "summary.md", "validation_episodes.txt"})
    EXPECT_TRUE(fs::exists(a / f)) << f;
  EXPECT_FALSE(fs::exists(a / "iteration_1_adam.pt")) << "only the last optimiser state is kept";
  // Every episode of the held-out scene (one per difficulty: the other scene has the rest), for a
  // choice among the iterations with qnav eval; summary.md gives the command.
  std::istringstream held(test::read_file(a / "validation_episodes.txt"));
  std::vector<std::string> ids;
  for (std::string id; std::getline(held, id);) ids.push_back(id);
  EXPECT_EQ(ids.size(), 3u) << test::read_file(a / "validation_episodes.txt");
  const std::string summary = test::read_file(a / "summary.md");
  EXPECT_NE(summary.find("'eval.episode_ids=[" + (ids.empty() ? std::string("?") : ids[0])), std::string::npos)
      << summary;
  const auto rows = curve_rows(a / "curves.csv");
  ASSERT_EQ(rows.size(), 3u) << test::read_file(a / "curves.csv");  // header, imitation, ppo
  EXPECT_EQ(rows[1].rfind("imitation,0,", 0), 0u) << rows[1];
  EXPECT_EQ(rows[2].rfind("ppo,1,", 0), 0u) << rows[2];

  // Resumed with one PPO iteration more: it continues after iteration 2 and keeps the first two.
  const auto more = test::run_command(qnav + " --ppo-iterations 2 --out " + a.string());
  ASSERT_EQ(more.exit_code, 0) << more.output;
  EXPECT_NE(more.output.find("resuming after iteration 2"), std::string::npos) << more.output;
  const auto resumed = curve_rows(a / "curves.csv");
  ASSERT_EQ(resumed.size(), 4u);
  EXPECT_EQ(resumed[1], rows[1]);
  EXPECT_EQ(resumed[2], rows[2]);

  // The same command from nothing in another folder: the same episodes, steps, returns and
  // validation, iteration for iteration; the losses of an iteration after the resume agree to
  // a relative 1e-4 (a reloaded optimiser sums in another order in the last bits).
  const auto again = test::run_command(qnav + " --ppo-iterations 2 --out " + b.string());
  ASSERT_EQ(again.exit_code, 0) << again.output;
  const auto fresh = curve_rows(b / "curves.csv");
  ASSERT_EQ(fresh.size(), resumed.size());
  for (size_t i = 1; i < fresh.size(); ++i) {
    std::vector<std::string> x, y;
    std::istringstream sx(fresh[i]), sy(resumed[i]);
    for (std::string f; std::getline(sx, f, ',');) x.push_back(f);
    for (std::string f; std::getline(sy, f, ',');) y.push_back(f);
    ASSERT_EQ(x.size(), y.size());
    for (size_t c = 0; c < x.size(); ++c)
      if (c >= 7 && c <= 9)  // policy_loss, value_loss, entropy
        EXPECT_NEAR(std::stod(x[c]), std::stod(y[c]), 1e-4 * std::max(1.0, std::abs(std::stod(y[c])))) << fresh[i];
      else
        EXPECT_EQ(x[c], y[c]) << "column " << c << ": " << fresh[i] << " vs " << resumed[i];
  }

  // The checkpoint drives the full method's pipeline.
  const auto check = test::run_command(std::string(QNAV_CLI) + " pipeline " + config.string() +
                                       " pipeline.selection_policy.checkpoint=" + (a / "gnn_pointer.pt").string());
  EXPECT_EQ(check.exit_code, 0) << check.output;

  // The run's iterations averaged (qnav average-policy) drive the pipeline too; one input, or
  // the output among the inputs, is a usage error.
  const std::string average = std::string(QNAV_CLI) + " average-policy ";
  const fs::path mean = scratch.path() / "mean.pt";
  const auto averaged = test::run_command(average + mean.string() + " " + (a / "iteration_1.pt").string() + " " +
                                          (a / "iteration_2.pt").string());
  ASSERT_EQ(averaged.exit_code, 0) << averaged.output;
  const auto drives = test::run_command(std::string(QNAV_CLI) + " pipeline " + config.string() +
                                        " pipeline.selection_policy.checkpoint=" + mean.string());
  EXPECT_EQ(drives.exit_code, 0) << drives.output;
  EXPECT_EQ(test::run_command(average + mean.string() + " " + (a / "iteration_1.pt").string()).exit_code, 2);
  EXPECT_EQ(test::run_command(average + mean.string() + " " + mean.string() + " " + (a / "iteration_1.pt").string())
                .exit_code,
            2);

  // Other settings in a folder with a run: refused, naming both.
  const auto mixed = test::run_command(qnav + " --ppo-iterations 2 --step-limit 4 --out " + a.string());
  EXPECT_NE(mixed.exit_code, 0);
  EXPECT_NE(mixed.output.find("other settings"), std::string::npos) << mixed.output;

  // More imitation iterations continue a run that has not started PPO, not one that has.
  const auto after_ppo = test::run_command(qnav + " --dagger-iterations 2 --ppo-iterations 2 --out " + a.string());
  EXPECT_NE(after_ppo.exit_code, 0);
  EXPECT_NE(after_ppo.output.find("other settings"), std::string::npos) << after_ppo.output;
  const fs::path c = scratch.path() / "c";
  ASSERT_EQ(test::run_command(qnav + " --ppo-iterations 0 --out " + c.string()).exit_code, 0);
  const auto imitated = curve_rows(c / "curves.csv");
  const auto longer = test::run_command(qnav + " --dagger-iterations 2 --ppo-iterations 0 --out " + c.string());
  ASSERT_EQ(longer.exit_code, 0) << longer.output;
  EXPECT_NE(longer.output.find("resuming after iteration 1"), std::string::npos) << longer.output;
  const auto extended = curve_rows(c / "curves.csv");
  ASSERT_EQ(extended.size(), 3u);
  EXPECT_EQ(extended[1], imitated[1]);
  EXPECT_EQ(extended[2].rfind("imitation,1,", 0), 0u) << extended[2];

  // Another label temperature is another run too; a temperature that is not a positive number
  // of metres is refused before anything runs.
  const auto warmer = test::run_command(qnav + " --temperature 0.25 --out " + a.string());
  EXPECT_NE(warmer.exit_code, 0);
  EXPECT_NE(warmer.output.find("temperature=0.25"), std::string::npos) << warmer.output;
  for (const char* bad : {"0", "-1", "nan", "metres"}) {
    const auto r = test::run_command(qnav + " --temperature " + bad + " --out " + a.string());
    EXPECT_NE(r.exit_code, 0) << bad;
    EXPECT_NE(r.output.find("temperature"), std::string::npos) << bad << ": " << r.output;
  }

  // The explorer's label is committed or raw, and only the observable expert has one.
  for (const std::string bad : {"--explorer-label held", "--explorer-label raw", "--expert observable --explorer-label"}) {
    const auto r = test::run_command(qnav + " " + bad + " --out " + a.string());
    EXPECT_NE(r.exit_code, 0) << bad;
    EXPECT_NE(r.output.find("explorer-label"), std::string::npos) << bad << ": " << r.output;
  }
  // A raw-label run is another run than the committed one in the same folder.
  const auto raw = test::run_command(qnav + " --expert observable --explorer-label raw --out " + a.string());
  EXPECT_NE(raw.exit_code, 0);
  EXPECT_NE(raw.output.find("explorer_label=raw"), std::string::npos) << raw.output;

  // Test scenes are never trained on.
  const auto refused = test::run_command(qnav + " --out " + a.string() + " dataset.split=test");
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.output.find("train split only"), std::string::npos) << refused.output;
}

}  // namespace
}  // namespace qnav

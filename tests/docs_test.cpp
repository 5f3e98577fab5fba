// Docs that cannot go stale: the config reference is regenerated and compared, the
// "write a plugin" walkthrough must quote the out-of-tree example that the slow test builds,
// and every shipped config composes and passes the parameter checks.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <set>

#include "qnav/config/config.hpp"
#include "qnav/pipeline.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/reference.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using qnav::test::read_file;

namespace {

const fs::path kSource = QNAV_SOURCE_DIR;

TEST(Docs, ConfigReferenceMatchesTheDeclarations) {
  qnav::PluginRegistry reg({QNAV_BUILD_PLUGIN_DIR});
  const std::string generated = qnav::config_reference_markdown(reg);
  const std::string committed = read_file(kSource / "docs" / "config_reference.md");
  EXPECT_EQ(committed, generated) << "docs/config_reference.md is out of date; regenerate it with\n"
                                     "  env -u QNAV_PLUGIN_PATH build/release/bin/qnav docs config-reference > "
                                     "docs/config_reference.md";
  // Every plugin in the product folder is documented.
  for (const auto* p : reg.list()) EXPECT_NE(committed.find("`" + p->type + "`"), std::string::npos) << p->type;
}

TEST(Docs, EveryShippedConfigComposesAndPassesTheChecks) {
  // What `qnav config show` checks for each: the defaults chain, every section's keys and every
  // stage's parameters against their declarations. A renamed key or plugin breaks here, not in
  // a user's run.
  qnav::PluginRegistry reg({QNAV_BUILD_PLUGIN_DIR});
  int checked = 0;
  for (const auto& e : fs::recursive_directory_iterator(kSource / "configs")) {
    if (e.path().extension() != ".yaml") continue;
    try {
      const qnav::Config config = qnav::Config::load(e.path().string(), {});
      qnav::Pipeline::check(config, reg);
      ++checked;
    } catch (const std::exception& ex) {
      ADD_FAILURE() << e.path() << ": " << ex.what();
    }
  }
  EXPECT_GE(checked, 25);
}

TEST(Docs, WritePluginWalkthroughQuotesTheExampleVerbatim) {
  const std::string doc = read_file(kSource / "docs" / "write_a_plugin.md");
  // Blocks are introduced by <!-- file: PATH --> followed by a fenced code block.
  const std::regex block(R"(<!-- file: ([^ ]+) -->\n```[a-z]*\n([\s\S]*?)```)");
  std::set<std::string> quoted;
  for (auto it = std::sregex_iterator(doc.begin(), doc.end(), block); it != std::sregex_iterator(); ++it) {
    const std::string path = (*it)[1];
    quoted.insert(path);
    ASSERT_TRUE(fs::exists(kSource / path)) << path;
    EXPECT_EQ((*it)[2].str(), read_file(kSource / path)) << "docs/write_a_plugin.md quotes " << path
                                                         << " out of date; paste the file again";
  }
  for (const auto& e : fs::directory_iterator(kSource / "examples" / "step_budget_stop")) {
    const std::string rel = fs::relative(e.path(), kSource).string();
    EXPECT_TRUE(quoted.count(rel)) << "docs/write_a_plugin.md does not quote " << rel;
  }
}

}  // namespace

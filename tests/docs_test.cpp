// Docs that cannot go stale: the config reference is regenerated and compared, and the
// "write a plugin" walkthrough must quote the out-of-tree example that the slow test builds.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <set>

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

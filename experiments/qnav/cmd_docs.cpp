// qnav docs config-reference
#include <iostream>

#include "commands.hpp"
#include "qnav/plugin/registry.hpp"
#include "qnav/reference.hpp"

namespace qnav::cli {

void help_docs() {
  std::cout << "usage: qnav docs config-reference\n\n"
               "Prints the config reference (docs/config_reference.md) generated from the declared\n"
               "parameters of the framework sections and of every plugin found.\n";
}

int run_docs(const Args& args) {
  if (args.size() != 1 || args[0] != "config-reference") return usage_error("docs: expected 'config-reference'", help_docs);
  std::cout << config_reference_markdown(PluginRegistry::global());
  return 0;
}

}  // namespace qnav::cli

#include <iostream>

#include "commands.hpp"

namespace qnav::cli {

bool wants_help(const Args& args) {
  for (const auto& a : args)
    if (a == "--help" || a == "-h") return true;
  return false;
}

bool split_config_args(const Args& args, std::string& config, std::vector<std::string>& overrides, std::string& error) {
  for (const auto& a : args) {
    if (a.rfind("--", 0) == 0) {
      error = "unknown option " + a;
      return false;
    }
    if (config.empty() && a.find('=') == std::string::npos) config = a;
    else if (a.find('=') != std::string::npos) overrides.push_back(a);
    else {
      error = "unexpected argument '" + a + "' (overrides look like key.path=value)";
      return false;
    }
  }
  if (config.empty()) {
    error = "missing CONFIG";
    return false;
  }
  return true;
}

int fail(const std::string& message) {
  std::cerr << "qnav: error: " << message << "\n";
  return 1;
}

int usage_error(const std::string& message, void (*help)()) {
  std::cerr << "qnav: " << message << "\n\n";
  help();
  return 2;
}

}  // namespace qnav::cli

#pragma once
// Error types. Every message names what went wrong and where: the file (and line), the key
// path and the offending value for configs; the stage, type, library and folders for plugins.
#include <stdexcept>
#include <string>

namespace qnav {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  ~Error() override;
};

// A config that cannot be read, composed or validated.
class ConfigError : public Error {
 public:
  using Error::Error;
  ~ConfigError() override;
};

// A plugin that cannot be found, loaded or created.
class PluginError : public Error {
 public:
  using Error::Error;
  ~PluginError() override;
};

}  // namespace qnav

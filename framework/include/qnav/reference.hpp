#pragma once
// Human-readable descriptions of the declared parameters: `qnav plugins --describe` and the
// generated config reference in docs/config_reference.md come from here.
#include <string>

#include "qnav/config/param_spec.hpp"

namespace qnav {

class PluginRegistry;
struct PluginInfo;

// A plain-text table of parameters (name, type, default, constraint, doc).
std::string describe_params_text(const ParamList& params);
// `qnav plugins --describe TYPE` for one plugin.
std::string describe_plugin_text(const PluginInfo& info);
// The whole config reference as Markdown: settings sections, pipeline slots, every plugin.
std::string config_reference_markdown(const PluginRegistry& registry);

}  // namespace qnav

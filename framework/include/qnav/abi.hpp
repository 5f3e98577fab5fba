#pragma once
// The plugin ABI version. Bump it whenever a change to a public header changes the layout or
// virtual table of anything a plugin touches (stage interfaces, types, Params, PluginInfo).
// Every plugin compiles this number into its registration; libqnav refuses registrations
// whose number differs from its own, so a stale .so is refused with a clear message instead
// of crashing. The signature of qnav::detail::submit_registration() never changes.
#define QNAV_ABI_VERSION 8

namespace qnav {
// The ABI version this libqnav was built with.
int abi_version();
// "major.minor.patch" of this libqnav.
const char* version_string();
}  // namespace qnav

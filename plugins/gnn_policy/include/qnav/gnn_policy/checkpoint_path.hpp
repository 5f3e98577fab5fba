#pragma once
#include <filesystem>
#include <string>

namespace qnav::gnn {

// Where a configured checkpoint is: the path itself when it names a file; else, for a bare
// file name (or "" = ours.pt), the committed checkpoints/gnn_pointer/ folder of the source tree,
// then the installed one. Throws qnav::Error listing what was searched.
std::filesystem::path resolve_checkpoint(const std::string& configured);

}  // namespace qnav::gnn

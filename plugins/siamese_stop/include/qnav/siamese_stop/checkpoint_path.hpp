#pragma once
// Where the learned stop's checkpoint is looked for.
#include <filesystem>
#include <string>

namespace qnav::siamese {

// `configured` when set (relative paths as given); else the committed checkpoint for the
// colour-histogram + WordNet encoders of ours_greedy, from the source tree or the install
// prefix. Throws qnav::Error listing what was searched when none exists.
std::filesystem::path resolve_checkpoint(const std::string& configured);

}  // namespace qnav::siamese

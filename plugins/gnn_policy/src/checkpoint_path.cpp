#include "qnav/gnn_policy/checkpoint_path.hpp"

#include <vector>

#include "qnav/error.hpp"

namespace qnav::gnn {

std::filesystem::path resolve_checkpoint(const std::string& configured) {
  const std::filesystem::path given = std::filesystem::path(configured.empty() ? std::string("ours.pt") : configured);
  if (!configured.empty() && std::filesystem::is_regular_file(given)) return given;
  std::vector<std::filesystem::path> candidates;
  if (!configured.empty()) candidates.push_back(given);
  if (!given.has_parent_path())
    for (const char* dir : {QNAV_GNN_SOURCE_CHECKPOINTS, QNAV_GNN_INSTALLED_CHECKPOINTS})
      candidates.push_back(std::filesystem::path(dir) / given);
  std::string searched;
  for (const auto& c : candidates) {
    if (std::filesystem::is_regular_file(c)) return c;
    searched += "\n  " + c.string();
  }
  throw Error("gnn policy checkpoint '" + given.string() + "' not found; train one with 'qnav train CONFIG' or set "
              "checkpoint: to its path. Searched:" + searched);
}

}  // namespace qnav::gnn

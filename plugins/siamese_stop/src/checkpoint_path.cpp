#include "qnav/siamese_stop/checkpoint_path.hpp"

#include <vector>

#include "qnav/error.hpp"

namespace qnav::siamese {

std::filesystem::path resolve_checkpoint(const std::string& configured) {
  if (!configured.empty()) return configured;
  const std::vector<std::filesystem::path> candidates = {QNAV_SIAMESE_SOURCE_CHECKPOINT, QNAV_SIAMESE_INSTALLED_CHECKPOINT};
  std::string searched;
  for (const auto& c : candidates) {
    if (std::filesystem::is_regular_file(c)) return c;
    searched += "\n  " + c.string();
  }
  throw Error("the default siamese stop checkpoint is missing; train one with 'qnav train-stop CONFIG' or set "
              "checkpoint: to its path. Searched:" + searched);
}

}  // namespace qnav::siamese

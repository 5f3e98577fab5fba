#pragma once
// Shards of one evaluation, for a cluster's scheduler (a Slurm job array, GNU parallel):
// `qnav eval CONFIG --shard K/N` evaluates every N-th episode of the run's selection, from the
// K-th on (K = 1..N, in the dataset's order), into its own results folder, and
// `qnav merge OUT SHARD_DIR...` joins the shards into one results folder whose records and
// summary are those one unsharded run would have written. docs/evaluation_at_scale.md.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "qnav/evaluation/metrics.hpp"

namespace qnav {

struct Shard {
  int index = 1;  // K, 1-based: Slurm's --array=1-N and GNU parallel's {#} count from 1
  int count = 0;  // N; 0 = not sharded
  bool active() const { return count > 0; }
  // Whether the episode at `position` (0-based) of the unsharded selection belongs to it.
  bool contains(std::size_t position) const {
    return !active() || static_cast<int>(position % static_cast<std::size_t>(count)) == index - 1;
  }
};

// "K/N" with 1 <= K <= N; throws Error naming the text and what is wrong.
Shard parse_shard(const std::string& text);
// "shard_K_of_N": the folder a shard writes into, under the run's results folder.
std::string shard_folder_name(const Shard& shard);

// shard.json in a shard's results folder: {"shard": K, "count": N, "selection": [every episode
// id of the unsharded selection, in order]}. The selection is what lets `qnav merge` name the
// episodes a shard is missing, and see shards of runs that selected different episodes
// (eval.max_episodes, eval.difficulties).
void write_shard_stamp(const std::filesystem::path& dir, const Shard& shard, const std::vector<std::string>& selection);

struct MergeReport {
  Summary summary;
  int shards = 0;
  int episodes = 0;  // in the merged selection
  int added = 0;     // records newly written to OUT (a repeated merge adds none)
};

// Checks that the shard folders hold one config (outside `eval`), one dataset (fingerprint) and
// one selection, that every shard 1..N is there once, that no episode is in two of them and
// that none is missing (Error naming the folder and the episode), then appends their records
// in selection order to OUT's episodes.jsonl, links or copies their pictures, and writes OUT's
// summary. OUT may already hold records only if they are the same records (a merge repeated).
// `oracles_of` names the oracle stages of the shards' config (config.yaml text).
MergeReport merge_shards(const std::filesystem::path& out, const std::vector<std::filesystem::path>& shard_dirs,
                         const std::function<std::vector<OracleStage>(const std::string& config_yaml)>& oracles_of,
                         const std::string& title);

}  // namespace qnav

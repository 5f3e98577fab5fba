#include "qnav/evaluation/shards.hpp"

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "qnav/error.hpp"
#include "qnav/evaluation/results_folder.hpp"

namespace fs = std::filesystem;

namespace qnav {

namespace {


// A whole non-negative integer, else -1.
int whole_number(const std::string& s) {
  if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stoi(s);
}

std::string shard_text(const Shard& s) { return std::to_string(s.index) + "/" + std::to_string(s.count); }

struct ShardFolder {
  fs::path dir;
  Shard shard;
  std::vector<std::string> selection;
  std::string config;
  DatasetStamp dataset;
};

ShardFolder read_shard_folder(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw Error(dir.string() + ": no such folder");
  const fs::path stamp = dir / "shard.json";
  if (!fs::exists(stamp))
    throw Error(dir.string() + ": not a shard's results folder (no shard.json); shards are written by "
                "`qnav eval CONFIG --shard K/N`");
  ShardFolder f;
  f.dir = dir;
  try {
    const nlohmann::json j = nlohmann::json::parse(read_text_file(stamp));
    f.shard.index = j.at("shard").get<int>();
    f.shard.count = j.at("count").get<int>();
    f.selection = j.at("selection").get<std::vector<std::string>>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(stamp.string() + ": not a shard stamp (" + e.what() + ")");
  }
  if (f.shard.count < 1 || f.shard.index < 1 || f.shard.index > f.shard.count)
    throw Error(stamp.string() + ": shard " + shard_text(f.shard) + " is not K/N with 1 <= K <= N");
  if (!fs::exists(dir / "config.yaml")) throw Error(dir.string() + ": no config.yaml; not a results folder");
  f.config = read_text_file(dir / "config.yaml");
  f.dataset = read_dataset_stamp(dir / "dataset.json");
  return f;
}

// Hard links where the file system allows (pictures are never rewritten), copies elsewhere.
void link_or_copy_tree(const fs::path& from, const fs::path& to) {
  if (!fs::is_directory(from)) return;
  for (const auto& entry : fs::recursive_directory_iterator(from)) {
    const fs::path target = to / fs::relative(entry.path(), from);
    if (entry.is_directory()) {
      fs::create_directories(target);
      continue;
    }
    if (fs::exists(target)) continue;
    fs::create_directories(target.parent_path());
    std::error_code ec;
    fs::create_hard_link(entry.path(), target, ec);
    if (ec) fs::copy_file(entry.path(), target);
  }
}

bool same_folder(const fs::path& a, const fs::path& b) {
  std::error_code ea, eb;
  const fs::path ca = fs::weakly_canonical(a, ea), cb = fs::weakly_canonical(b, eb);
  return !ea && !eb && ca == cb;
}

}  // namespace

Shard parse_shard(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return Error("--shard " + text + ": " + why + "; expected K/N with 1 <= K <= N (e.g. --shard 1/4)");
  };
  const size_t slash = text.find('/');
  if (slash == std::string::npos) throw bad("no '/'");
  Shard s;
  s.index = whole_number(text.substr(0, slash));
  s.count = whole_number(text.substr(slash + 1));
  if (s.index < 0 || s.count < 0) throw bad("K and N must be whole numbers");
  if (s.count < 1) throw bad("N must be at least 1");
  if (s.index < 1 || s.index > s.count) throw bad("K must be between 1 and N (shards count from 1)");
  return s;
}

std::string shard_folder_name(const Shard& s) {
  return "shard_" + std::to_string(s.index) + "_of_" + std::to_string(s.count);
}

void write_shard_stamp(const fs::path& dir, const Shard& shard, const std::vector<std::string>& selection) {
  const nlohmann::json j{{"shard", shard.index}, {"count", shard.count}, {"selection", selection}};
  fs::create_directories(dir);
  const fs::path tmp = dir / "shard.json.tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(1) << "\n";
    if (!out) throw Error(tmp.string() + ": cannot write");
  }
  fs::rename(tmp, dir / "shard.json");
}

MergeReport merge_shards(const fs::path& out, const std::vector<fs::path>& shard_dirs,
                         const std::function<std::vector<OracleStage>(const std::string&)>& oracles_of,
                         const std::string& title) {
  if (shard_dirs.empty()) throw Error("merge: no shard folders given");
  std::vector<ShardFolder> shards;
  for (const auto& dir : shard_dirs) {
    if (same_folder(dir, out))
      throw Error(out.string() + ": is one of the shard folders; merge into another folder");
    shards.push_back(read_shard_folder(dir));
  }
  const ShardFolder& first = shards.front();
  const std::string identity = result_identity(first.config);
  std::map<int, const ShardFolder*> by_index;
  for (const auto& s : shards) {
    const std::string where = s.dir.string() + " (shard " + shard_text(s.shard) + ")";
    const std::string versus = " than " + first.dir.string() + " (shard " + shard_text(first.shard) + ")";
    if (s.shard.count != first.shard.count)
      throw Error(where + ": is one of " + std::to_string(s.shard.count) + " shards, " + first.dir.string() +
                  " one of " + std::to_string(first.shard.count) + "; merge the shards of one split");
    if (result_identity(s.config) != identity)
      throw Error(where + ": holds results of another config" + versus + " (compare their config.yaml)");
    if (s.dataset.fingerprint != first.dataset.fingerprint)
      throw Error(where + ": ran on another dataset" + versus + ": " + describe_dataset(s.dataset) + " vs " +
                  describe_dataset(first.dataset));
    if (s.selection != first.selection)
      throw Error(where + ": its run selected other episodes" + versus + " (" + std::to_string(s.selection.size()) +
                  " vs " + std::to_string(first.selection.size()) +
                  " episodes; compare eval.max_episodes, eval.difficulties and eval.episode_ids in their config.yaml)");
    const auto [it, fresh] = by_index.emplace(s.shard.index, &s);
    if (!fresh)
      throw Error(s.dir.string() + " and " + it->second->dir.string() + " are both shard " + shard_text(s.shard));
  }
  for (int k = 1; k <= first.shard.count; ++k)
    if (!by_index.count(k)) {
      Shard missing;
      missing.index = k;
      missing.count = first.shard.count;
      throw Error("shard " + shard_text(missing) + " is missing: none of the folders given is it (next to " +
                  first.dir.string() + " it would be " + (first.dir.parent_path() / shard_folder_name(missing)).string() +
                  ")");
    }

  // Every record of the selection, from exactly one shard.
  const std::set<std::string> selected(first.selection.begin(), first.selection.end());
  std::map<std::string, std::pair<EpisodeRecord, const ShardFolder*>> records;
  for (const auto& s : shards) {
    const ResultsFolder folder(s.dir, s.config, &s.dataset);  // reads the records, as a resume would
    for (const auto& r : folder.finished()) {
      if (!selected.count(r.episode_id)) continue;  // outside this run's selection (an earlier, larger run)
      const auto [it, fresh] = records.emplace(r.episode_id, std::make_pair(r, &s));
      if (!fresh)
        throw Error("episode " + r.episode_id + " is in both " + it->second.second->dir.string() + " and " +
                    s.dir.string() + ": shards must not overlap (was one shard run into another's folder?)");
    }
  }
  std::vector<EpisodeRecord> merged;
  for (size_t i = 0; i < first.selection.size(); ++i) {
    const std::string& id = first.selection[i];
    const auto it = records.find(id);
    if (it != records.end()) {
      merged.push_back(it->second.first);
      continue;
    }
    const int k = static_cast<int>(i % static_cast<size_t>(first.shard.count)) + 1;
    const ShardFolder& owner = *by_index.at(k);
    size_t more = 0;
    for (size_t j = i + 1; j < first.selection.size(); ++j) more += records.count(first.selection[j]) == 0;
    throw Error(owner.dir.string() + " (shard " + shard_text(owner.shard) + "): no record of episode " + id +
                (more ? " (and " + std::to_string(more) + " more episodes missing)" : std::string()) +
                ": the shard did not finish; rerun its `qnav eval CONFIG --shard " + shard_text(owner.shard) +
                "` command, then merge again");
  }

  const ResultsWriterLock writer(out);
  ResultsFolder target(out, first.config, &first.dataset);
  MergeReport report;
  report.shards = static_cast<int>(shards.size());
  report.episodes = static_cast<int>(merged.size());
  for (const auto& r : merged) {
    if (target.is_finished(r.episode_id)) {
      for (const auto& old : target.finished())
        if (old.episode_id == r.episode_id && to_json_line(old) != to_json_line(r))
          throw Error(out.string() + ": already holds another record of episode " + r.episode_id +
                      " than the shards; merge into an empty folder");
      continue;
    }
    target.append(r);
    ++report.added;
  }
  for (const auto& s : shards) {
    link_or_copy_tree(s.dir / "pictures", out / "pictures");
    link_or_copy_tree(s.dir / "memory", out / "memory");
  }
  report.summary = summarize(merged);
  report.summary.oracles = oracles_of(first.config);
  target.write_summary(report.summary, title);
  return report;
}

}  // namespace qnav

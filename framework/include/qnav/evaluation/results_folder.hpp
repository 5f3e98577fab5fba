#pragma once
// A results folder: config.yaml (merged), dataset.json (which dataset its episodes came from),
// episodes.jsonl (appended and flushed as each episode ends, so a killed run loses at most the
// episode in flight), summary.json, summary.md and pictures/. Reopening a folder resumes:
// finished episodes are read back and skipped.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "qnav/episode_io.hpp"
#include "qnav/evaluation/episode_record.hpp"
#include "qnav/evaluation/metrics.hpp"

namespace qnav {

// What a results folder keeps of its dataset (dataset.json). Episode ids repeat across
// datasets ("test_easy_000"), so without it a resume on a regenerated or another dataset
// would skip new episodes as finished and mix the results of two sets of episodes.
struct DatasetStamp {
  std::string fingerprint;  // dataset_fingerprint(): equal fingerprints, same episodes
  std::filesystem::path dir;  // where the dataset was read from (a moved dataset still matches)
  std::string name, split;
  std::uint64_t seed = 0;
  int episodes = 0;
  std::map<std::string, double> episode_settings;
};
DatasetStamp dataset_stamp(const Dataset& dataset, const std::filesystem::path& dir);
// The whole content of a results-folder file ("" when it cannot be read).
std::string read_text_file(const std::filesystem::path& file);
// Reads a folder's dataset.json; throws Error naming the file when it is not a stamp.
DatasetStamp read_dataset_stamp(const std::filesystem::path& file);
// "DIR (name/split, seed S, N episodes, fingerprint F)", for messages.
std::string describe_dataset(const DatasetStamp& dataset);
// A folder's summary.json, read back (summary_from_json). Throws Error naming the folder when
// it does not exist, and summary.json when it is missing or not a summary.
Summary read_summary(const std::filesystem::path& dir);
// The finished records of an episodes.jsonl, read without changing it: each episode's first
// record, in file order; a torn last line (a run killed mid-write, no newline) is not a record
// and is counted in `dropped`. Throws Error naming the file and line when a complete line is
// not a record. A missing file has no records.
struct RecordsFile {
  std::vector<EpisodeRecord> records;
  std::uintmax_t good_bytes = 0;  // the length of the file's complete records
  size_t dropped = 0;
};
RecordsFile read_records_file(const std::filesystem::path& jsonl);
// The config text without its `eval` section: which episodes run, pictures, workers and the
// output folder do not change a result, so records of configs with equal identities belong
// together (a resume, the shards of one run).
std::string result_identity(const std::string& config_yaml);

// Held by the one process that writes a results folder (`qnav eval`, `qnav merge`), before
// the folder is read: a second writer would append every episode twice and could truncate
// the first one's half-written line as "torn". An flock on <dir>/.writer.lock, so a killed
// writer leaves no stale lock. Throws Error naming the folder and the holder's pid when the
// lock is held.
class ResultsWriterLock {
 public:
  explicit ResultsWriterLock(const std::filesystem::path& dir);
  ~ResultsWriterLock();
  ResultsWriterLock(const ResultsWriterLock&) = delete;
  ResultsWriterLock& operator=(const ResultsWriterLock&) = delete;

 private:
  int fd_ = -1;
};

class ResultsFolder {
 public:
  // Creates `dir` if needed. If it already holds a config.yaml that differs from
  // `config_yaml` outside its `eval` section, throws Error: results of two configs must not mix.
  // With `dataset`, the same holds for the dataset: finished records made on a dataset of
  // another fingerprint, or in a folder that does not say which dataset they came from, are
  // an Error naming both datasets and what differs; nothing is deleted. A folder without
  // finished records takes the new stamp.
  ResultsFolder(const std::filesystem::path& dir, const std::string& config_yaml,
                const DatasetStamp* dataset = nullptr);

  const std::filesystem::path& dir() const { return dir_; }
  // Records already in episodes.jsonl. A torn last line (a run killed mid-write) is dropped
  // and the file truncated to the last complete record.
  const std::vector<EpisodeRecord>& finished() const { return finished_; }
  bool is_finished(const std::string& episode_id) const { return finished_ids_.count(episode_id) > 0; }
  // Appends one record and flushes it to disk before returning.
  void append(const EpisodeRecord& record);
  void write_summary(const Summary& summary, const std::string& title) const;
  std::filesystem::path picture_path(const std::string& episode_id) const { return picture_path(dir_, episode_id); }
  // The same for a folder not opened here: worker processes write pictures while only the
  // parent owns episodes.jsonl.
  static std::filesystem::path picture_path(const std::filesystem::path& dir, const std::string& episode_id);
  size_t dropped_lines() const { return dropped_; }

 private:
  // Reads the complete records; returns the bytes they take (a torn last line lies beyond).
  std::uintmax_t read_finished(const std::filesystem::path& jsonl);
  void check_dataset(const DatasetStamp& dataset) const;

  std::filesystem::path dir_;
  std::vector<EpisodeRecord> finished_;
  std::set<std::string> finished_ids_;
  size_t dropped_ = 0;
};

}  // namespace qnav

#pragma once
// A results folder: config.yaml (merged), episodes.jsonl (appended and flushed as each episode
// ends, so a killed run loses at most the episode in flight), summary.json, summary.md and
// pictures/. Reopening a folder resumes: finished episodes are read back and skipped.
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "qnav/evaluation/episode_record.hpp"
#include "qnav/evaluation/metrics.hpp"

namespace qnav {

class ResultsFolder {
 public:
  // Creates `dir` if needed. If it already holds a config.yaml that differs from
  // `config_yaml` outside its `eval` section, throws Error: results of two configs must not mix.
  ResultsFolder(const std::filesystem::path& dir, const std::string& config_yaml);

  const std::filesystem::path& dir() const { return dir_; }
  // Records already in episodes.jsonl. A torn last line (a run killed mid-write) is dropped
  // and the file truncated to the last complete record.
  const std::vector<EpisodeRecord>& finished() const { return finished_; }
  bool is_finished(const std::string& episode_id) const { return finished_ids_.count(episode_id) > 0; }
  // Appends one record and flushes it to disk before returning.
  void append(const EpisodeRecord& record);
  void write_summary(const Summary& summary, const std::string& title) const;
  std::filesystem::path picture_path(const std::string& episode_id) const;
  size_t dropped_lines() const { return dropped_; }

 private:
  std::filesystem::path dir_;
  std::vector<EpisodeRecord> finished_;
  std::set<std::string> finished_ids_;
  size_t dropped_ = 0;
};

}  // namespace qnav

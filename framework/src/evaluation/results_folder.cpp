#include "qnav/evaluation/results_folder.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <sstream>

#include <yaml-cpp/yaml.h>

#include "qnav/error.hpp"

namespace fs = std::filesystem;

namespace qnav {

namespace {
std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

namespace {
// The config without its `eval` section: which episodes run, pictures and the output folder
// do not change a result, so a rerun on a subset or with pictures off still resumes.
std::string result_identity(const std::string& yaml) {
  try {
    YAML::Node n = YAML::Load(yaml);
    if (n.IsMap()) n.remove("eval");
    YAML::Emitter e;
    e << n;
    return e.c_str();
  } catch (const YAML::Exception&) {
    return yaml;
  }
}
}  // namespace

ResultsFolder::ResultsFolder(const fs::path& dir, const std::string& config_yaml) : dir_(dir) {
  fs::create_directories(dir_);
  const fs::path cfg = dir_ / "config.yaml";
  if (fs::exists(cfg)) {
    if (result_identity(slurp(cfg)) != result_identity(config_yaml))
      throw Error(dir_.string() + ": holds results of a different config (compare its config.yaml); "
                  "use another --out folder or delete this one");
  } else {
    const fs::path tmp = dir_ / "config.yaml.tmp";
    std::ofstream(tmp) << config_yaml;
    fs::rename(tmp, cfg);
  }
  const fs::path jsonl = dir_ / "episodes.jsonl";
  if (!fs::exists(jsonl)) return;
  std::ifstream in(jsonl);
  std::string line;
  std::uintmax_t good_bytes = 0, offset = 0;
  while (std::getline(in, line)) {
    const bool complete_line = !in.eof();  // getline hit '\n'
    offset += line.size() + (complete_line ? 1 : 0);
    if (line.empty()) {
      good_bytes = offset;
      continue;
    }
    if (!complete_line) {
      ++dropped_;  // the record a killed run was writing: drop it, the episode runs again
      break;
    }
    try {
      EpisodeRecord r = record_from_json_line(line);
      if (finished_ids_.insert(r.episode_id).second) finished_.push_back(std::move(r));
      good_bytes = offset;
    } catch (const Error& e) {
      // A complete line that does not parse is not a torn write: never delete finished results.
      throw Error(jsonl.string() + ":" + std::to_string(finished_.size() + dropped_ + 1) + ": " + e.what() +
                  " (written by another qnav version? move the folder aside or use another --out)");
    }
  }
  in.close();
  if (good_bytes < fs::file_size(jsonl)) fs::resize_file(jsonl, good_bytes);
}

void ResultsFolder::append(const EpisodeRecord& record) {
  const std::string line = to_json_line(record) + "\n";
  const fs::path jsonl = dir_ / "episodes.jsonl";
  const int fd = ::open(jsonl.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) throw Error(jsonl.string() + ": cannot open for appending");
  size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(fd, line.data() + done, line.size() - done);
    if (n <= 0) {
      ::close(fd);
      throw Error(jsonl.string() + ": write failed");
    }
    done += static_cast<size_t>(n);
  }
  ::fsync(fd);  // a finished episode survives a crash or a kill of the whole run
  ::close(fd);
  finished_ids_.insert(record.episode_id);
  finished_.push_back(record);
}

void ResultsFolder::write_summary(const Summary& summary, const std::string& title) const {
  auto write_atomic = [&](const std::string& name, const std::string& text) {
    const fs::path tmp = dir_ / (name + ".tmp");
    std::ofstream(tmp) << text;
    fs::rename(tmp, dir_ / name);
  };
  write_atomic("summary.json", summary_json(summary));
  write_atomic("summary.md", summary_markdown(summary, title));
}

fs::path ResultsFolder::picture_path(const std::string& episode_id) const {
  return dir_ / "pictures" / (episode_id + ".png");
}

}  // namespace qnav

#include "qnav/evaluation/results_folder.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <nlohmann/json.hpp>
#include <iomanip>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "qnav/error.hpp"

namespace fs = std::filesystem;

namespace qnav {

std::string read_text_file(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

namespace {
}  // namespace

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

namespace {

nlohmann::json stamp_json(const DatasetStamp& d) {
  nlohmann::json j{{"fingerprint", d.fingerprint}, {"dir", d.dir.string()}, {"dataset", d.name},
                   {"split", d.split},             {"seed", d.seed},         {"episodes", d.episodes},
                   {"episode_settings", nlohmann::json::object()}};
  for (const auto& [key, value] : d.episode_settings) j["episode_settings"][key] = value;
  return j;
}

DatasetStamp read_stamp(const fs::path& file) {
  try {
    const nlohmann::json j = nlohmann::json::parse(read_text_file(file));
    DatasetStamp d;
    d.fingerprint = j.at("fingerprint").get<std::string>();
    d.dir = j.at("dir").get<std::string>();
    d.name = j.at("dataset").get<std::string>();
    d.split = j.at("split").get<std::string>();
    d.seed = j.at("seed").get<std::uint64_t>();
    d.episodes = j.at("episodes").get<int>();
    for (const auto& [key, value] : j.at("episode_settings").items()) d.episode_settings[key] = value.get<double>();
    return d;
  } catch (const nlohmann::json::exception& e) {
    throw Error(file.string() + ": not a dataset stamp (" + e.what() + "); move the folder aside or use another --out");
  }
}

std::string number_text(double v) {
  std::ostringstream os;
  os << std::setprecision(12) << v;
  return os.str();
}

std::string describe(const DatasetStamp& d) {
  return d.dir.string() + " (" + d.name + "/" + d.split + ", seed " + std::to_string(d.seed) + ", " +
         std::to_string(d.episodes) + " episodes, fingerprint " + d.fingerprint + ")";
}

// "seed 0 -> 1; camera.width 256 -> 128", or what is left when every listed field agrees.
std::string differences(const DatasetStamp& was, const DatasetStamp& now) {
  std::vector<std::string> out;
  if (was.name != now.name || was.split != now.split)
    out.push_back("dataset " + was.name + "/" + was.split + " -> " + now.name + "/" + now.split);
  if (was.seed != now.seed) out.push_back("seed " + std::to_string(was.seed) + " -> " + std::to_string(now.seed));
  if (was.episodes != now.episodes)
    out.push_back("episodes " + std::to_string(was.episodes) + " -> " + std::to_string(now.episodes));
  std::set<std::string> keys;
  for (const auto& kv : was.episode_settings) keys.insert(kv.first);
  for (const auto& kv : now.episode_settings) keys.insert(kv.first);
  for (const auto& key : keys) {
    const auto a = was.episode_settings.find(key), b = now.episode_settings.find(key);
    const bool in_was = a != was.episode_settings.end(), in_now = b != now.episode_settings.end();
    if (in_was != in_now || (in_was && a->second != b->second))
      out.push_back(key + " " + (in_was ? number_text(a->second) : "(not recorded)") + " -> " +
                    (in_now ? number_text(b->second) : "(not recorded)"));
  }
  if (out.empty()) return "the episodes themselves (the dataset was regenerated or edited since)";
  std::string text;
  for (const auto& x : out) text += (text.empty() ? "" : "; ") + x;
  return text;
}

void write_atomic(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.string() + ".tmp";
  std::ofstream(tmp) << text;
  fs::rename(tmp, file);
}
}  // namespace

DatasetStamp read_dataset_stamp(const fs::path& file) { return read_stamp(file); }
std::string describe_dataset(const DatasetStamp& dataset) { return describe(dataset); }

DatasetStamp dataset_stamp(const Dataset& dataset, const fs::path& dir) {
  DatasetStamp d;
  d.fingerprint = dataset_fingerprint(dataset);
  d.dir = dir;
  d.name = dataset.name;
  d.split = dataset.split;
  d.seed = dataset.seed;
  d.episodes = static_cast<int>(dataset.episodes.size());
  d.episode_settings = dataset.episode_settings;
  return d;
}

ResultsWriterLock::ResultsWriterLock(const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path file = dir / ".writer.lock";
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(file.string() + ": cannot open the writer lock: " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    std::string holder;
    char buf[32] = {};
    if (::pread(fd_, buf, sizeof buf - 1, 0) > 0) holder = buf;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw Error(dir.string() + ": another qnav process" + (holder.empty() ? "" : " (pid " + holder + ")") +
                  " is writing into this results folder; wait for it to finish or use another --out folder");
    throw Error(file.string() + ": cannot lock: " + std::strerror(err));
  }
  // The pid only feeds the message above; if it cannot be written the lock still holds.
  const std::string pid = std::to_string(::getpid());
  [[maybe_unused]] const bool written =
      ::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, pid.data(), pid.size(), 0) == static_cast<ssize_t>(pid.size());
}

ResultsWriterLock::~ResultsWriterLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

ResultsFolder::ResultsFolder(const fs::path& dir, const std::string& config_yaml, const DatasetStamp* dataset)
    : dir_(dir) {
  fs::create_directories(dir_);
  const fs::path cfg = dir_ / "config.yaml";
  if (fs::exists(cfg)) {
    if (result_identity(read_text_file(cfg)) != result_identity(config_yaml))
      throw Error(dir_.string() + ": holds results of a different config (compare its config.yaml); "
                  "use another --out folder or delete this one");
  } else {
    const fs::path tmp = dir_ / "config.yaml.tmp";
    std::ofstream(tmp) << config_yaml;
    fs::rename(tmp, cfg);
  }
  const fs::path jsonl = dir_ / "episodes.jsonl";
  const std::uintmax_t good_bytes = read_finished(jsonl);
  if (dataset) check_dataset(*dataset);
  // Only now, once the records are known to belong here: drop a torn last line.
  if (fs::exists(jsonl) && good_bytes < fs::file_size(jsonl)) fs::resize_file(jsonl, good_bytes);
}

void ResultsFolder::check_dataset(const DatasetStamp& dataset) const {
  const fs::path file = dir_ / "dataset.json";
  const bool stamped = fs::exists(file);
  if (!finished_.empty()) {
    const std::string count =
        std::to_string(finished_.size()) + " finished episode" + (finished_.size() == 1 ? "" : "s");
    const std::string how = "; use another --out folder, or delete " + dir_.string() + " to start over";
    if (!stamped)
      throw Error(dir_.string() + ": holds " + count + " but no dataset.json (written by an older qnav), so they " +
                  "cannot be told apart from episodes of " + describe(dataset) + how);
    const DatasetStamp was = read_stamp(file);
    if (was.fingerprint == dataset.fingerprint) return;
    throw Error(dir_.string() + ": holds " + count + " of another dataset: they were run on " + describe(was) +
                ", this run reads " + describe(dataset) + "; what differs: " + differences(was, dataset) + how);
  }
  if (!stamped || read_stamp(file).fingerprint != dataset.fingerprint)
    write_atomic(file, stamp_json(dataset).dump(1) + "\n");
}

RecordsFile read_records_file(const fs::path& jsonl) {
  RecordsFile out;
  if (!fs::exists(jsonl)) return out;
  std::ifstream in(jsonl);
  std::string line;
  std::set<std::string> ids;
  std::uintmax_t offset = 0;
  size_t lines = 0;
  while (std::getline(in, line)) {
    const bool complete_line = !in.eof();  // getline hit '\n'
    offset += line.size() + (complete_line ? 1 : 0);
    if (line.empty()) {
      out.good_bytes = offset;
      continue;
    }
    ++lines;
    if (!complete_line) {
      ++out.dropped;  // the record a killed run was writing: not a finished episode
      break;
    }
    try {
      EpisodeRecord r = record_from_json_line(line);
      if (ids.insert(r.episode_id).second) out.records.push_back(std::move(r));
      out.good_bytes = offset;
    } catch (const Error& e) {
      // A complete line that does not parse is not a torn write: never delete finished results.
      throw Error(jsonl.string() + ":" + std::to_string(lines) + ": " + e.what() +
                  " (written by another qnav version? move the folder aside or use another --out)");
    }
  }
  return out;
}

std::uintmax_t ResultsFolder::read_finished(const fs::path& jsonl) {
  RecordsFile file = read_records_file(jsonl);
  dropped_ += file.dropped;
  for (auto& r : file.records)
    if (finished_ids_.insert(r.episode_id).second) finished_.push_back(std::move(r));
  return file.good_bytes;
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

Summary read_summary(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw Error(dir.string() + ": no such results folder");
  const fs::path file = dir / "summary.json";
  if (!fs::is_regular_file(file)) throw Error(file.string() + ": missing (the folder holds no summary)");
  return summary_from_json(read_text_file(file), file.string());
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

fs::path ResultsFolder::picture_path(const fs::path& dir, const std::string& episode_id) {
  return dir / "pictures" / (episode_id + ".png");
}

}  // namespace qnav

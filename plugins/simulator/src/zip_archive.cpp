#include "zip_archive.hpp"

#include <zip.h>

#include <algorithm>
#include <cctype>
#include <utility>

#include "qnav/error.hpp"

namespace qnav::sim {

namespace {

std::string to_lower(std::string s) {
  // ASCII only: archive names are compared byte-wise, and folding UTF-8 bytes would corrupt them.
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string libzip_message(int code) {
  zip_error_t error;
  zip_error_init_with_code(&error, code);
  std::string message = zip_error_strerror(&error);
  zip_error_fini(&error);
  return message;
}

}  // namespace

std::string normalize_zip_path(const std::string& path) {
  std::vector<std::string> parts;
  std::string part;
  auto flush = [&] {
    if (part == "..") {
      if (!parts.empty()) parts.pop_back();
    } else if (!part.empty() && part != ".") {
      parts.push_back(part);
    }
    part.clear();
  };
  for (char c : path) {
    if (c == '/' || c == '\\') {
      flush();
    } else {
      part += c;
    }
  }
  flush();
  std::string out;
  for (const std::string& p : parts) {
    if (!out.empty()) out += '/';
    out += p;
  }
  return out;
}

std::string join_zip_path(const std::string& dir, const std::string& relative) {
  if (!relative.empty() && (relative[0] == '/' || relative[0] == '\\')) return normalize_zip_path(relative);
  return normalize_zip_path(dir.empty() ? relative : dir + "/" + relative);
}

std::string zip_dirname(const std::string& path) {
  const std::string p = normalize_zip_path(path);
  const size_t slash = p.rfind('/');
  return slash == std::string::npos ? std::string() : p.substr(0, slash);
}

ZipArchive::ZipArchive(const std::filesystem::path& path) : path_(path) {
  int code = 0;
  zip_ = zip_open(path.c_str(), ZIP_RDONLY, &code);
  if (!zip_) throw Error("cannot open zip archive '" + path.string() + "': " + libzip_message(code));

  const zip_int64_t n = zip_get_num_entries(zip_, 0);
  names_.reserve(static_cast<size_t>(std::max<zip_int64_t>(n, 0)));
  for (zip_int64_t i = 0; i < n; ++i) {
    const char* name = zip_get_name(zip_, static_cast<zip_uint64_t>(i), 0);
    if (!name) continue;  // a deleted slot; cannot happen read-only, but costs nothing to skip
    names_.emplace_back(name);
    index_.emplace(names_.back(), static_cast<size_t>(i));
    lower_.emplace(to_lower(names_.back()), names_.back());  // first of case-duplicates wins
  }
}

ZipArchive::~ZipArchive() { close(); }

ZipArchive::ZipArchive(ZipArchive&& other) noexcept
    : path_(std::move(other.path_)),
      zip_(std::exchange(other.zip_, nullptr)),
      names_(std::move(other.names_)),
      index_(std::move(other.index_)),
      lower_(std::move(other.lower_)) {}

ZipArchive& ZipArchive::operator=(ZipArchive&& other) noexcept {
  if (this != &other) {
    close();
    path_ = std::move(other.path_);
    zip_ = std::exchange(other.zip_, nullptr);
    names_ = std::move(other.names_);
    index_ = std::move(other.index_);
    lower_ = std::move(other.lower_);
  }
  return *this;
}

void ZipArchive::close() noexcept {
  // Read-only: nothing to write back, so discard rather than close (which could fail).
  if (zip_) zip_discard(zip_);
  zip_ = nullptr;
}

bool ZipArchive::contains(const std::string& name) const { return index_.count(name) > 0; }

std::optional<std::string> ZipArchive::resolve(const std::string& name) const {
  const std::string normalized = normalize_zip_path(name);
  if (contains(normalized)) return normalized;
  const auto it = lower_.find(to_lower(normalized));
  if (it != lower_.end()) return it->second;
  return std::nullopt;
}

std::string ZipArchive::read(const std::string& name) const {
  const std::string where = "'" + name + "' in zip archive '" + path_.string() + "'";
  if (!zip_) throw Error("cannot read " + where + ": archive is closed");
  const std::optional<std::string> stored = resolve(name);
  if (!stored) throw Error("cannot read " + where + ": no such entry");
  const zip_uint64_t index = index_.at(*stored);

  zip_stat_t st;
  zip_stat_init(&st);
  if (zip_stat_index(zip_, index, 0, &st) != 0 || !(st.valid & ZIP_STAT_SIZE))
    throw Error("cannot read " + where + ": " + zip_strerror(zip_));

  zip_file_t* file = zip_fopen_index(zip_, index, 0);
  if (!file) throw Error("cannot read " + where + ": " + zip_strerror(zip_));
  std::string data(static_cast<size_t>(st.size), '\0');
  zip_uint64_t done = 0;
  while (done < st.size) {
    const zip_int64_t got = zip_fread(file, data.data() + done, st.size - done);
    if (got <= 0) {
      const std::string message = got < 0 ? zip_file_strerror(file) : "entry is shorter than its stored size";
      zip_fclose(file);
      throw Error("cannot read " + where + ": " + message);
    }
    done += static_cast<zip_uint64_t>(got);
  }
  // zip_fclose reports CRC mismatches, i.e. a corrupt entry that still decompressed.
  const int rc = zip_fclose(file);
  if (rc != 0) throw Error("cannot read " + where + ": " + libzip_message(rc));
  return data;
}

}  // namespace qnav::sim

#pragma once
// A small read-only RAII wrapper over libzip, used for Sweet Home 3D .sh3f catalogs and
// sweethome3d.jar. One ZipArchive must not be used from several threads at once (libzip handles
// are not thread-safe); open one per thread or per load instead, which is cheap.
#include <filesystem>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

struct zip;

namespace qnav::sim {

// Normalises a path inside an archive: backslashes become '/', "." and empty components are
// dropped and ".." removes the previous component (never climbing above the archive root).
std::string normalize_zip_path(const std::string& path);
// `relative` resolved against the folder `dir` (both archive paths); a `relative` starting with
// '/' is taken from the archive root, as Sweet Home 3D does for model#N.
std::string join_zip_path(const std::string& dir, const std::string& relative);
// The folder part of an archive path ("" for a file at the root).
std::string zip_dirname(const std::string& path);

class ZipArchive {
 public:
  // Throws qnav::Error naming the archive when it cannot be opened or is not a zip.
  explicit ZipArchive(const std::filesystem::path& path);
  ~ZipArchive();
  ZipArchive(const ZipArchive&) = delete;
  ZipArchive& operator=(const ZipArchive&) = delete;
  ZipArchive(ZipArchive&& other) noexcept;
  ZipArchive& operator=(ZipArchive&& other) noexcept;

  const std::filesystem::path& path() const { return path_; }
  // All entry names (folders end with '/'), in archive order.
  const std::vector<std::string>& names() const { return names_; }
  // Exact (already normalised) name lookup.
  bool contains(const std::string& name) const;
  // The stored name for `name` after normalisation, matched exactly or, failing that, ignoring
  // case (catalogs made on Windows often differ in case from the files they reference).
  std::optional<std::string> resolve(const std::string& name) const;
  // The whole uncompressed entry. `name` is resolved as above. Throws qnav::Error naming the
  // archive and the entry when it is missing or cannot be decompressed.
  std::string read(const std::string& name) const;

 private:
  void close() noexcept;

  std::filesystem::path path_;
  zip* zip_ = nullptr;
  std::vector<std::string> names_;
  std::unordered_map<std::string, size_t> index_;        // name -> libzip index
  std::unordered_map<std::string, std::string> lower_;   // lower-case name -> stored name
};

}  // namespace qnav::sim

#pragma once
// The Sweet Home 3D furniture catalogs that Debian ships (package sweethome3d-furniture):
// .sh3f zip archives holding OBJ + MTL + textures and a PluginFurnitureCatalog.properties file
// with name#N, category#N, tags#N, model#N, width#N / depth#N / height#N (cm), elevation#N,
// modelRotation#N, doorOrWindow#N, creator#N, ... Models are scaled to their catalog size the
// way Sweet Home 3D does it.
//
// Axes: Sweet Home 3D models are y-up with their front towards +z. qnav is z-up; a loaded model
// has width along x, depth along y, height along z, its front facing -y, its footprint centred
// on the origin and its bottom at z = 0.
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "qnav/sim/mesh.hpp"

namespace qnav::sim {

struct CatalogEntry {
  std::string id;        // id#N, e.g. "Scopia#bed1"
  std::string name;      // name#N, e.g. "Bed"
  std::string category;  // category#N, e.g. "Bedroom"
  std::vector<std::string> tags;
  std::string creator;
  std::string license;   // the catalog's license line
  std::filesystem::path archive;  // the .sh3f file
  std::string model;     // path of the OBJ inside the archive, without the leading '/'
  double width = 0, depth = 0, height = 0;  // metres (catalog values are cm)
  double elevation = 0;                     // metres above the floor
  double drop_on_top_elevation = -1;        // metres; fraction-of-height semantics resolved; -1 = none
  Eigen::Matrix3d model_rotation = Eigen::Matrix3d::Identity();  // modelRotation#N, row-major
  bool door_or_window = false;
  bool movable = true;
  bool multi_part = false;
};

class FurnitureCatalog {
 public:
  // Reads the catalogs of the given .sh3f files. Throws qnav::Error naming the file when an
  // archive cannot be opened or its properties cannot be parsed. Entries whose model is
  // missing from the archive are skipped and counted in skipped().
  static FurnitureCatalog load(const std::vector<std::filesystem::path>& sh3f_files);
  // /usr/share/sweethome3d/furniture/*.sh3f, sorted (empty if the package is not installed).
  static std::vector<std::filesystem::path> default_files();

  const std::vector<CatalogEntry>& entries() const { return entries_; }
  size_t skipped() const { return skipped_; }

  // The entry's mesh (OBJ + MTL + textures read from the archive through assimp), rotated by
  // modelRotation, converted to z-up, scaled to width x depth x height and placed as described
  // above. Cached: repeated calls return the same mesh. Throws qnav::Error naming the archive
  // and model for an unreadable or empty model.
  std::shared_ptr<const TriMesh> load_model(const CatalogEntry& entry) const;

  // A texture image (JPEG or PNG) read from any zip archive (a .sh3f or sweethome3d.jar).
  static std::shared_ptr<const Texture> load_texture(const std::filesystem::path& archive, const std::string& path);

 private:
  // Loaded meshes by archive and entry id. The mutex would make the catalog non-movable, so the
  // cache lives behind a pointer (load() returns by value; copies share the cache).
  struct Cache {
    std::mutex mutex;
    std::map<std::string, std::shared_ptr<const TriMesh>> meshes;
  };
  std::vector<CatalogEntry> entries_;
  size_t skipped_ = 0;
  std::shared_ptr<Cache> cache_ = std::make_shared<Cache>();
};

}  // namespace qnav::sim

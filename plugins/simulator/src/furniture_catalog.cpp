// Sweet Home 3D furniture catalogs (.sh3f): the catalog properties and the OBJ models, read
// straight from the zip through assimp and placed the way Sweet Home 3D places them.
#include "qnav/sim/furniture_catalog.hpp"

#include <assimp/IOStream.hpp>
#include <assimp/IOSystem.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/LU>
#include <algorithm>
#include <charconv>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "qnav/error.hpp"
#include "qnav/sim/properties.hpp"
#include "zip_archive.hpp"

namespace qnav::sim {

std::shared_ptr<const Texture> decode_texture(const std::string& bytes, const std::string& name);

namespace {

constexpr const char* kCatalogProperties = "PluginFurnitureCatalog.properties";
constexpr double kCm = 0.01;

std::string trim(const std::string& s) {
  const char* blanks = " \t\f\r\n";
  const size_t b = s.find_first_not_of(blanks);
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(blanks) - b + 1);
}

// ---------------------------------------------------------------------------------------------
// Catalog properties

// Reads the values of one catalog entry (keys "name#N", ...) with errors naming file and key.
class EntryReader {
 public:
  EntryReader(const std::map<std::string, std::string>& props, const std::filesystem::path& file, int index)
      : props_(props), file_(file), suffix_("#" + std::to_string(index)) {}

  std::optional<std::string> text(const std::string& key) const {
    const auto it = props_.find(key + suffix_);
    if (it == props_.end()) return std::nullopt;
    return it->second;
  }
  std::string required_text(const std::string& key) const {
    const std::optional<std::string> v = text(key);
    if (!v || trim(*v).empty()) fail(key, "is missing");
    return trim(*v);
  }
  // Java's Float.parseFloat accepts a leading '+' and surrounding blanks; from_chars does not
  // (and, unlike strtod, it ignores the C locale, which must not change how catalogs read).
  double number(const std::string& key, const std::string& value) const {
    std::string s = trim(value);
    if (!s.empty() && s[0] == '+') s.erase(0, 1);
    double x = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(x))
      fail(key, "is not a number: '" + value + "'");
    return x;
  }
  double optional_number(const std::string& key, double fallback) const {
    const std::optional<std::string> v = text(key);
    return v && !trim(*v).empty() ? number(key, *v) : fallback;
  }
  double positive_length(const std::string& key) const {
    const double cm = number(key, required_text(key));
    if (cm <= 0) fail(key, "must be positive, got " + trim(*text(key)));
    return cm * kCm;
  }
  bool flag(const std::string& key, bool fallback) const {
    const std::optional<std::string> v = text(key);
    if (!v || trim(*v).empty()) return fallback;
    std::string s = trim(*v);
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (s == "true") return true;
    if (s == "false") return false;
    fail(key, "is not true or false: '" + *v + "'");
  }
  Eigen::Matrix3d rotation(const std::string& key) const {
    const std::optional<std::string> v = text(key);
    if (!v || trim(*v).empty()) return Eigen::Matrix3d::Identity();
    std::vector<double> values;
    size_t pos = 0;
    const std::string& s = *v;
    while (true) {
      pos = s.find_first_not_of(" \t\f,", pos);
      if (pos == std::string::npos) break;
      const size_t end = s.find_first_of(" \t\f,", pos);
      values.push_back(number(key, s.substr(pos, end - pos)));
      pos = end;
    }
    if (values.size() != 9) fail(key, "needs 9 numbers, got " + std::to_string(values.size()) + ": '" + s + "'");
    Eigen::Matrix3d m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m(r, c) = values[static_cast<size_t>(3 * r + c)];
    if (std::abs(m.determinant()) < 1e-9) fail(key, "is singular: '" + s + "'");
    return m;
  }

  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw Error("furniture catalog '" + file_.string() + "': " + key + suffix_ + " " + why);
  }

 private:
  const std::map<std::string, std::string>& props_;
  const std::filesystem::path& file_;
  std::string suffix_;
};

std::vector<std::string> split_tags(const std::string& s) {
  std::vector<std::string> tags;
  size_t pos = 0;
  while (pos <= s.size()) {
    const size_t comma = std::min(s.find(',', pos), s.size());
    std::string tag = trim(s.substr(pos, comma - pos));
    if (!tag.empty()) tags.push_back(std::move(tag));
    pos = comma + 1;
  }
  return tags;
}

// Entry numbers present in the catalog. Sweet Home 3D stops at the first gap; collecting all
// numbers instead keeps an entry that follows a deleted one.
std::vector<int> entry_indices(const std::map<std::string, std::string>& props) {
  std::vector<int> indices;
  for (const auto& kv : props) {
    const std::string& key = kv.first;
    const size_t hash = key.rfind('#');
    if (hash == std::string::npos || hash + 1 >= key.size()) continue;
    const std::string field = key.substr(0, hash);
    if (field != "id" && field != "name" && field != "model") continue;
    int index = 0;
    const auto [end, ec] = std::from_chars(key.data() + hash + 1, key.data() + key.size(), index);
    if (ec == std::errc() && end == key.data() + key.size() && index > 0) indices.push_back(index);
  }
  std::sort(indices.begin(), indices.end());
  indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  return indices;
}

// ---------------------------------------------------------------------------------------------
// Textures

// Decoded textures by (archive, path), held weakly: models sharing a texture share one decoded
// image while any mesh uses it, and nothing stays decoded after the last user is gone.
struct TextureCache {
  std::mutex mutex;
  std::map<std::string, std::weak_ptr<const Texture>> textures;
};

TextureCache& texture_cache() {
  static TextureCache cache;
  return cache;
}

std::shared_ptr<const Texture> cached_texture(const ZipArchive& zip, const std::string& path) {
  const std::optional<std::string> stored = zip.resolve(path);
  if (!stored) throw Error("texture '" + path + "' not found in zip archive '" + zip.path().string() + "'");
  std::error_code ec;  // absolute() fails only for odd paths; the path as given still keys them
  const std::filesystem::path absolute = std::filesystem::absolute(zip.path(), ec);
  const std::string key = (ec ? zip.path() : absolute).lexically_normal().string() + '\n' + *stored;

  TextureCache& cache = texture_cache();
  {
    std::lock_guard<std::mutex> lock(cache.mutex);
    const auto it = cache.textures.find(key);
    if (it != cache.textures.end())
      if (std::shared_ptr<const Texture> hit = it->second.lock()) return hit;
  }
  // Decoding is the slow part; it runs unlocked, and a texture decoded twice by racing threads
  // is resolved below in favour of the first one stored.
  std::shared_ptr<const Texture> texture =
      decode_texture(zip.read(*stored), "'" + *stored + "' in '" + zip.path().string() + "'");
  std::lock_guard<std::mutex> lock(cache.mutex);
  std::weak_ptr<const Texture>& slot = cache.textures[key];
  if (std::shared_ptr<const Texture> existing = slot.lock()) return existing;
  slot = texture;
  return texture;
}

// ---------------------------------------------------------------------------------------------
// assimp file access from the zip

class MemoryStream final : public Assimp::IOStream {
 public:
  explicit MemoryStream(std::string data) : data_(std::move(data)) {}
  size_t Read(void* buffer, size_t size, size_t count) override {
    if (size == 0 || count == 0 || pos_ >= data_.size()) return 0;
    const size_t items = std::min(count, (data_.size() - pos_) / size);
    std::memcpy(buffer, data_.data() + pos_, items * size);
    pos_ += items * size;
    return items;
  }
  size_t Write(const void*, size_t, size_t) override { return 0; }
  aiReturn Seek(size_t offset, aiOrigin origin) override {
    // Offsets are unsigned, so from the end they count backwards (assimp's own streams agree).
    if (origin == aiOrigin_END) offset = offset <= data_.size() ? data_.size() - offset : SIZE_MAX;
    if (origin == aiOrigin_CUR) offset = offset <= data_.size() - pos_ ? pos_ + offset : SIZE_MAX;
    if (offset > data_.size()) return aiReturn_FAILURE;
    pos_ = offset;
    return aiReturn_SUCCESS;
  }
  size_t Tell() const override { return pos_; }
  size_t FileSize() const override { return data_.size(); }
  void Flush() override {}

 private:
  std::string data_;
  size_t pos_ = 0;
};

// Serves the archive's files to assimp. Names are tried relative to the model's folder first
// (OBJ files name their MTL relative to themselves), then from the archive root (assimp may
// already have prefixed the folder), each exactly and then ignoring case.
class ZipIOSystem final : public Assimp::IOSystem {
 public:
  ZipIOSystem(const ZipArchive& zip, std::string dir) : zip_(zip), dir_(std::move(dir)) {}

  bool Exists(const char* file) const override { return locate(file).has_value(); }
  char getOsSeparator() const override { return '/'; }
  Assimp::IOStream* Open(const char* file, const char* mode) override {
    if (mode && std::strpbrk(mode, "wa+")) return nullptr;  // the archive is read-only
    const std::optional<std::string> name = locate(file);
    if (!name) return nullptr;
    try {
      return new MemoryStream(zip_.read(*name));
    } catch (const Error& e) {
      // assimp swallows exceptions and carries on without an MTL; remember why so that a corrupt
      // entry fails the load instead of silently dropping the materials.
      read_error_ = e.what();
      return nullptr;
    }
  }
  void Close(Assimp::IOStream* stream) override { delete stream; }
  bool ComparePaths(const char* one, const char* second) const override {
    return normalize_zip_path(one) == normalize_zip_path(second);
  }
  const std::string& read_error() const { return read_error_; }

 private:
  std::optional<std::string> locate(const char* file) const {
    if (!file) return std::nullopt;
    const std::string name = normalize_zip_path(file);
    const bool prefixed = !dir_.empty() && name.compare(0, dir_.size() + 1, dir_ + "/") == 0;
    if (!prefixed && file[0] != '/' && file[0] != '\\')
      if (std::optional<std::string> r = zip_.resolve(join_zip_path(dir_, name))) return r;
    return zip_.resolve(name);
  }

  const ZipArchive& zip_;
  std::string dir_;
  std::string read_error_;
};

// ---------------------------------------------------------------------------------------------
// Models

// The archive path of a texture an MTL names. Exporters often write the absolute path on the
// author's disk ("C:/Documents and Settings/.../wood.jpg"), so the bare file name next to the
// model is tried too. A texture that is not shipped leaves the material untextured, as Sweet
// Home 3D shows it, rather than failing the whole model.
std::optional<std::string> find_texture(const ZipArchive& zip, const std::string& dir, const std::string& name) {
  if (std::optional<std::string> path = zip.resolve(join_zip_path(dir, name))) return path;
  const std::string base = normalize_zip_path(name);
  const size_t slash = base.rfind('/');
  if (slash == std::string::npos) return std::nullopt;
  return zip.resolve(join_zip_path(dir, base.substr(slash + 1)));
}

TriMesh collect_meshes(const aiScene& scene, const ZipArchive& zip, const std::string& dir) {
  TriMesh mesh;
  for (unsigned i = 0; i < scene.mNumMaterials; ++i) {
    const aiMaterial& in = *scene.mMaterials[i];
    Material out;
    aiString name;
    if (in.Get(AI_MATKEY_NAME, name) == AI_SUCCESS) out.name = name.C_Str();
    aiColor3D kd;
    if (in.Get(AI_MATKEY_COLOR_DIFFUSE, kd) == AI_SUCCESS) out.diffuse = Eigen::Vector3f(kd.r, kd.g, kd.b);
    aiString texture;
    if (in.GetTexture(aiTextureType_DIFFUSE, 0, &texture) == AI_SUCCESS && texture.length > 0) {
      if (std::optional<std::string> path = find_texture(zip, dir, texture.C_Str())) out.texture = cached_texture(zip, *path);
    }
    mesh.materials.push_back(std::move(out));
  }
  if (mesh.materials.empty()) mesh.materials.emplace_back();  // assimp normally adds a default one

  bool any_uvs = false;
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) any_uvs = any_uvs || scene.mMeshes[m]->HasTextureCoords(0);

  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh& in = *scene.mMeshes[m];
    if (!(in.mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    const int offset = static_cast<int>(mesh.positions.size());
    for (unsigned v = 0; v < in.mNumVertices; ++v) {
      const aiVector3D& p = in.mVertices[v];
      mesh.positions.emplace_back(p.x, p.y, p.z);
      if (!any_uvs) continue;
      if (in.HasTextureCoords(0)) {
        mesh.uvs.emplace_back(in.mTextureCoords[0][v].x, in.mTextureCoords[0][v].y);
      } else {
        mesh.uvs.emplace_back(0.f, 0.f);  // untextured part of a partly textured model
      }
    }
    for (unsigned f = 0; f < in.mNumFaces; ++f) {
      const aiFace& face = in.mFaces[f];
      if (face.mNumIndices != 3) continue;
      mesh.triangles.emplace_back(offset + static_cast<int>(face.mIndices[0]), offset + static_cast<int>(face.mIndices[1]),
                                  offset + static_cast<int>(face.mIndices[2]));
      mesh.triangle_material.push_back(static_cast<int>(in.mMaterialIndex));
    }
  }
  mesh.triangle_instance.assign(mesh.triangles.size(), -1);
  return mesh;
}

// Sweet Home 3D's placement: rotate the raw model by modelRotation, stretch its bounding box to
// width (x) x height (y) x depth (z), then (our part) turn y-up into z-up with (x, y, z) ->
// (x, -z, y), a proper rotation that turns the model's +z front towards -y, and put the centre
// of the footprint at the origin and the bottom at z = 0. Done in double: models are often in
// centimetres far from their origin.
void place_model(TriMesh& mesh, const CatalogEntry& entry) {
  std::vector<Eigen::Vector3d> p(mesh.positions.size());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (size_t i = 0; i < p.size(); ++i) {
    p[i] = entry.model_rotation * mesh.positions[i].cast<double>();
    lo = lo.cwiseMin(p[i]);
    hi = hi.cwiseMax(p[i]);
  }
  const Eigen::Vector3d size(entry.width, entry.height, entry.depth);
  const Eigen::Vector3d extent = hi - lo;
  Eigen::Vector3d scale;
  for (int k = 0; k < 3; ++k) scale[k] = extent[k] > 1e-12 ? size[k] / extent[k] : 1.0;  // a flat model stays flat
  const Eigen::Vector3d origin(0.5 * (lo.x() + hi.x()), lo.y(), 0.5 * (lo.z() + hi.z()));
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector3d q = (p[i] - origin).cwiseProduct(scale);
    mesh.positions[i] = Eigen::Vector3f(static_cast<float>(q.x()), static_cast<float>(-q.z()), static_cast<float>(q.y()));
  }
  // A mirroring modelRotation would turn the triangles inside out; keep them facing outwards.
  if (entry.model_rotation.determinant() < 0)
    for (Eigen::Vector3i& t : mesh.triangles) std::swap(t[1], t[2]);
}

TriMesh read_model(const CatalogEntry& entry) {
  const std::string what = "model '" + entry.model + "' of furniture catalog '" + entry.archive.string() + "'";
  const ZipArchive zip(entry.archive);
  const std::optional<std::string> model = zip.resolve(entry.model);
  if (!model) throw Error(what + ": not in the archive");
  const std::string dir = zip_dirname(*model);

  // Declared after `zip`: the importer owns the IO system, which reads from `zip`.
  Assimp::Importer importer;
  auto* io = new ZipIOSystem(zip, dir);
  importer.SetIOHandler(io);
  // Normals and the like are dropped before vertices are joined: TriMesh has no use for them
  // and per-face normals would otherwise keep every corner of a flat-shaded model distinct.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS, aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS |
                                                          aiComponent_COLORS | aiComponent_BONEWEIGHTS |
                                                          aiComponent_ANIMATIONS | aiComponent_LIGHTS |
                                                          aiComponent_CAMERAS);
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const unsigned flags = aiProcess_RemoveComponent | aiProcess_Triangulate | aiProcess_SortByPType |
                         aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices | aiProcess_GenUVCoords;
  const aiScene* scene = nullptr;
  try {
    scene = importer.ReadFile(*model, flags);
  } catch (const std::exception& e) {
    throw Error(what + ": " + e.what());
  }
  if (!io->read_error().empty()) throw Error(what + ": " + io->read_error());
  if (!scene) throw Error(what + ": " + importer.GetErrorString());

  TriMesh mesh;
  try {
    mesh = collect_meshes(*scene, zip, dir);
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
  if (mesh.triangles.empty()) throw Error(what + ": no triangles");
  place_model(mesh, entry);
  mesh.validate(what);
  return mesh;
}

}  // namespace

std::shared_ptr<const Texture> decode_texture(const std::string& bytes, const std::string& name) {
  if (bytes.empty() || bytes.size() > static_cast<size_t>(INT_MAX))
    throw Error("cannot decode texture " + name + ": " + std::to_string(bytes.size()) + " bytes");
  const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
  // Texture coordinates refer to the stored pixels (Java's ImageIO, which Sweet Home 3D uses,
  // ignores EXIF orientation), so OpenCV must not rotate the image either.
  const cv::Mat bgr = cv::imdecode(raw, cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION);
  if (bgr.empty() || bgr.type() != CV_8UC3) throw Error("cannot decode texture " + name + ": not a readable image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  auto texture = std::make_shared<Texture>();
  texture->name = name;
  texture->width = rgb.cols;
  texture->height = rgb.rows;
  texture->rgb.resize(static_cast<size_t>(rgb.cols) * static_cast<size_t>(rgb.rows) * 3);
  for (int r = 0; r < rgb.rows; ++r)
    std::memcpy(texture->rgb.data() + static_cast<size_t>(r) * static_cast<size_t>(rgb.cols) * 3, rgb.ptr(r),
                static_cast<size_t>(rgb.cols) * 3);
  return texture;
}


// ---------------------------------------------------------------------------------------------

FurnitureCatalog FurnitureCatalog::load(const std::vector<std::filesystem::path>& sh3f_files) {
  FurnitureCatalog catalog;
  for (const std::filesystem::path& file : sh3f_files) {
    const ZipArchive zip(file);
    if (!zip.contains(kCatalogProperties))
      throw Error("furniture catalog '" + file.string() + "': no " + kCatalogProperties + " in the archive");
    std::map<std::string, std::string> props;
    try {
      props = parse_properties(zip.read(kCatalogProperties));
    } catch (const Error& e) {
      throw Error("furniture catalog '" + file.string() + "': " + kCatalogProperties + ": " + e.what());
    }
    const auto license = props.find("license");

    for (int index : entry_indices(props)) {
      const EntryReader r(props, file, index);
      CatalogEntry entry;
      entry.archive = file;
      entry.model = normalize_zip_path(r.required_text("model"));  // drops the leading '/'
      entry.name = r.required_text("name");
      entry.id = trim(r.text("id").value_or(""));
      if (entry.id.empty()) entry.id = file.stem().string() + "#" + entry.model;  // ids key the cache
      entry.category = trim(r.text("category").value_or(""));
      entry.tags = split_tags(r.text("tags").value_or(""));
      entry.creator = trim(r.text("creator").value_or(""));
      entry.license = trim(r.text("license").value_or(license != props.end() ? license->second : ""));
      entry.width = r.positive_length("width");
      entry.depth = r.positive_length("depth");
      entry.height = r.positive_length("height");
      entry.elevation = r.optional_number("elevation", 0.0) * kCm;
      // In the catalog this is centimetres above the bottom of the piece (Sweet Home 3D turns it
      // into a fraction of the height only when the piece enters a home); negative means none.
      const double drop = r.optional_number("dropOnTopElevation", -1.0);
      entry.drop_on_top_elevation = drop < 0 ? -1.0 : drop * kCm;
      entry.model_rotation = r.rotation("modelRotation");
      entry.door_or_window = r.flag("doorOrWindow", false);
      entry.movable = r.flag("movable", true);
      entry.multi_part = r.flag("multiPartModel", false);

      const std::optional<std::string> stored = zip.resolve(entry.model);
      if (!stored) {
        ++catalog.skipped_;
        continue;
      }
      entry.model = *stored;
      catalog.entries_.push_back(std::move(entry));
    }
  }
  return catalog;
}

std::vector<std::filesystem::path> FurnitureCatalog::default_files() {
  const std::filesystem::path dir = "/usr/share/sweethome3d/furniture";
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return files;
  for (const auto& item : std::filesystem::directory_iterator(dir, ec)) {
    if (item.path().extension() == ".sh3f" && item.is_regular_file(ec)) files.push_back(item.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::shared_ptr<const TriMesh> FurnitureCatalog::load_model(const CatalogEntry& entry) const {
  if (!cache_) throw Error("FurnitureCatalog::load_model on a moved-from catalog");
  // The archive is part of the key so that equal ids in two catalogs cannot share a mesh.
  const std::string key = entry.archive.string() + '\n' + entry.id;
  {
    std::lock_guard<std::mutex> lock(cache_->mutex);
    const auto it = cache_->meshes.find(key);
    if (it != cache_->meshes.end()) return it->second;
  }
  // Loading runs unlocked so that threads can load different models at once; if two threads
  // load the same one, the first stored wins and both return it.
  auto mesh = std::make_shared<const TriMesh>(read_model(entry));
  std::lock_guard<std::mutex> lock(cache_->mutex);
  return cache_->meshes.emplace(key, std::move(mesh)).first->second;
}

std::shared_ptr<const Texture> FurnitureCatalog::load_texture(const std::filesystem::path& archive,
                                                              const std::string& path) {
  const ZipArchive zip(archive);
  return cached_texture(zip, path);
}

}  // namespace qnav::sim

// Sweet Home 3D catalog reader: properties grammar, mesh helpers, and the five catalogs Debian's
// sweethome3d-furniture ships (tests needing them skip when the package is not installed).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <set>
#include <type_traits>

#include "qnav/error.hpp"
#include "qnav/sim/furniture_catalog.hpp"
#include "qnav/sim/mesh.hpp"
#include "qnav/sim/properties.hpp"

namespace qnav::sim {
namespace {

// ------------------------------------------------------------------------------------------------
// parse_properties

TEST(Properties, SeparatorsCommentsAndBlanks) {
  const auto p = parse_properties(
      "# a comment\n"
      "! another comment\n"
      "\n"
      "a=1\n"
      "b : two words\n"
      "   c   3\n"
      "d=\n"
      "e\n"
      "a=overridden\n");
  EXPECT_EQ(p.at("a"), "overridden");  // the last value wins, as in Java
  EXPECT_EQ(p.at("b"), "two words");
  EXPECT_EQ(p.at("c"), "3");
  EXPECT_EQ(p.at("d"), "");
  EXPECT_EQ(p.at("e"), "");
  EXPECT_EQ(p.count("# a comment"), 0u);
  EXPECT_EQ(p.size(), 5u);
}

TEST(Properties, ContinuationLines) {
  const auto p = parse_properties(
      "long = first \\\n"
      "        second \\\r\n"
      "\tthird\n"
      "even=ends in a backslash\\\\\n"
      "after=ok\n"
      "# a comment ending in a backslash does not continue \\\n"
      "next=1\n"
      "last=end of file \\");
  EXPECT_EQ(p.at("long"), "first second third");
  EXPECT_EQ(p.at("even"), "ends in a backslash\\");
  EXPECT_EQ(p.at("after"), "ok");
  EXPECT_EQ(p.at("next"), "1");
  EXPECT_EQ(p.at("last"), "end of file ");
}

TEST(Properties, Escapes) {
  const auto p = parse_properties(
      "euro=Bill 10\\u20ac\n"
      "key\\:with\\=separators\\ and\\ blanks = v\\:a\\=l\n"
      "tab=a\\tb\n"
      "emoji=\\uD83D\\uDE00\n"
      "other=\\q\n");
  EXPECT_EQ(p.at("euro"), "Bill 10\xE2\x82\xAC");
  EXPECT_EQ(p.at("key:with=separators and blanks"), "v:a=l");
  EXPECT_EQ(p.at("tab"), "a\tb");
  EXPECT_EQ(p.at("emoji"), "\xF0\x9F\x98\x80");  // a UTF-16 surrogate pair becomes one code point
  EXPECT_EQ(p.at("other"), "q");
  EXPECT_THROW(parse_properties("bad=\\u12G4\n"), qnav::Error);
}

TEST(Properties, Latin1IsConvertedToUtf8) {
  EXPECT_EQ(parse_properties("name=Caf\xE9 \xA9\n").at("name"), "Caf\xC3\xA9 \xC2\xA9");
  // Text that is already UTF-8 is kept as it is.
  EXPECT_EQ(parse_properties("name=Caf\xC3\xA9\n").at("name"), "Caf\xC3\xA9");
}

// ------------------------------------------------------------------------------------------------
// TriMesh

TriMesh unit_triangle() {
  TriMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}};
  m.triangle_material = {0};
  m.triangle_instance = {-1};
  m.materials.resize(1);
  return m;
}

TEST(TriMesh, BoundsAndTransform) {
  EXPECT_TRUE(TriMesh().bounds().isEmpty());
  TriMesh m = unit_triangle();
  m.transform(Eigen::Affine3f(Eigen::Translation3f(1, 2, 3)));
  EXPECT_TRUE(m.bounds().min().isApprox(Eigen::Vector3f(1, 2, 3)));
  EXPECT_TRUE(m.bounds().max().isApprox(Eigen::Vector3f(2, 3, 3)));
}

TEST(TriMesh, AppendOffsetsIndicesAndTagsInstances) {
  TriMesh scene = unit_triangle();
  TriMesh object = unit_triangle();
  object.uvs = {{0, 0}, {1, 0}, {0, 1}};
  object.materials[0].name = "object";
  scene.append(object, Eigen::Affine3f(Eigen::Translation3f(0, 0, 5)), 7);
  scene.validate("appended");
  ASSERT_EQ(scene.positions.size(), 6u);
  EXPECT_EQ(scene.triangles[1], Eigen::Vector3i(3, 4, 5));
  EXPECT_EQ(scene.triangle_material[1], 1);
  EXPECT_EQ(scene.materials[1].name, "object");
  EXPECT_EQ(scene.triangle_instance, (std::vector<int>{-1, 7}));
  EXPECT_FLOAT_EQ(scene.positions[4].z(), 5.f);
  ASSERT_EQ(scene.uvs.size(), 6u);  // the part without UVs got zeros
  EXPECT_EQ(scene.uvs[0], Eigen::Vector2f::Zero());
  EXPECT_EQ(scene.uvs[4], Eigen::Vector2f(1, 0));
}

TEST(TriMesh, ValidateNamesTheProblem) {
  TriMesh bad_index = unit_triangle();
  bad_index.triangles[0][2] = 3;
  try {
    bad_index.validate("my model");
    FAIL() << "no error";
  } catch (const qnav::Error& e) {
    EXPECT_NE(std::string(e.what()).find("my model"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("3"), std::string::npos) << e.what();
  }
  TriMesh nan = unit_triangle();
  nan.positions[1].x() = std::nanf("");
  EXPECT_THROW(nan.validate("nan"), qnav::Error);
  TriMesh bad_material = unit_triangle();
  bad_material.triangle_material[0] = 1;
  EXPECT_THROW(bad_material.validate("material"), qnav::Error);
  TriMesh bad_counts = unit_triangle();
  bad_counts.triangle_instance.clear();
  EXPECT_THROW(bad_counts.validate("counts"), qnav::Error);
  TriMesh bad_uvs = unit_triangle();
  bad_uvs.uvs.resize(2);
  EXPECT_THROW(bad_uvs.validate("uvs"), qnav::Error);
}

// ------------------------------------------------------------------------------------------------
// The Debian catalogs

static_assert(std::is_move_constructible_v<FurnitureCatalog>, "load() returns by value");

class DebianCatalogs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto files = FurnitureCatalog::default_files();
    if (files.size() < 5) return;
    const auto start = std::chrono::steady_clock::now();
    catalog_ = std::make_unique<FurnitureCatalog>(FurnitureCatalog::load(files));
    std::printf("parsing %zu catalogs: %.1f ms\n", files.size(),
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  static void TearDownTestSuite() { catalog_.reset(); }
  void SetUp() override {
    ASSERT_TRUE(catalog_) << "sweethome3d-furniture is not installed (scripts/setup.sh installs it)";
  }

  static const CatalogEntry* find(const std::string& field, const std::string& value) {
    for (const CatalogEntry& e : catalog_->entries())
      if ((field == "name" ? e.name : e.id) == value) return &e;
    return nullptr;
  }

  // The loaded mesh has exactly the catalog size, its bottom at z = 0 and its footprint centred.
  static void expect_placed(const CatalogEntry& e, const TriMesh& mesh) {
    const Eigen::AlignedBox3f box = mesh.bounds();
    const double mm = 1e-3;
    EXPECT_NEAR(box.sizes().x(), e.width, mm) << e.id;
    EXPECT_NEAR(box.sizes().y(), e.depth, mm) << e.id;
    EXPECT_NEAR(box.sizes().z(), e.height, mm) << e.id;
    EXPECT_NEAR(box.min().z(), 0.0, mm) << e.id;
    EXPECT_NEAR(box.center().x(), 0.0, mm) << e.id;
    EXPECT_NEAR(box.center().y(), 0.0, mm) << e.id;
  }

  static std::unique_ptr<FurnitureCatalog> catalog_;
};

std::unique_ptr<FurnitureCatalog> DebianCatalogs::catalog_;

TEST_F(DebianCatalogs, ParsesAllEntries) {
  const auto& entries = catalog_->entries();
  EXPECT_GT(entries.size(), 700u);
  EXPECT_EQ(catalog_->skipped(), 0u);
  std::set<std::string> categories, ids;
  for (const CatalogEntry& e : entries) {
    EXPECT_GT(e.width, 0) << e.id;
    EXPECT_GT(e.depth, 0) << e.id;
    EXPECT_GT(e.height, 0) << e.id;
    EXPECT_LT(std::max({e.width, e.depth, e.height}), 100.0) << e.id << ": sizes must be metres";
    EXPECT_FALSE(e.name.empty()) << e.id;
    EXPECT_FALSE(e.model.empty()) << e.id;
    EXPECT_NE(e.model.front(), '/') << e.id;
    EXPECT_FALSE(e.license.empty()) << e.id;
    EXPECT_NEAR(std::abs(e.model_rotation.determinant()), 1.0, 1e-3) << e.id;
    categories.insert(e.category);
    ids.insert(e.id);
  }
  EXPECT_EQ(ids.size(), entries.size()) << "ids must be unique";
  for (const char* c : {"Bedroom", "Kitchen", "Living room", "Bathroom", "Lights"})
    EXPECT_TRUE(categories.count(c)) << c;
}

TEST_F(DebianCatalogs, ReadsEntryFields) {
  const CatalogEntry* basin = find("id", "Scopia#bathroom3");
  ASSERT_NE(basin, nullptr) << "Scopia#bathroom3 is not in the Debian catalogs";
  EXPECT_EQ(basin->name, "Washbasin");
  EXPECT_EQ(basin->category, "Bathroom");
  EXPECT_EQ(basin->model, "scopia/bathroom3/bathroom3.obj");
  EXPECT_NEAR(basin->width, 0.719, 1e-9);
  EXPECT_NEAR(basin->depth, 0.403, 1e-9);
  EXPECT_NEAR(basin->height, 0.484, 1e-9);
  EXPECT_NEAR(basin->elevation, 0.42, 1e-9);
  EXPECT_NEAR(basin->drop_on_top_elevation, 0.349, 1e-9);
  EXPECT_FALSE(basin->movable);
  EXPECT_FALSE(basin->door_or_window);
  EXPECT_TRUE(basin->multi_part);
  EXPECT_NE(basin->license.find("Creative Commons"), std::string::npos);
  // ISO-8859-1 in the file, UTF-8 here.
  EXPECT_NE(basin->license.find("\xC2\xA9"), std::string::npos) << basin->license;
}

TEST_F(DebianCatalogs, LoadsModelsAtTheirCatalogSize) {
  for (const char* name : {"Bed", "Chair", "Table", "Bookcase"}) {
    const CatalogEntry* e = find("name", name);
    ASSERT_NE(e, nullptr) << name;
    const auto mesh = catalog_->load_model(*e);
    ASSERT_TRUE(mesh);
    EXPECT_GT(mesh->triangle_count(), 0u) << e->id;
    mesh->validate(e->id);
    expect_placed(*e, *mesh);
    EXPECT_EQ(mesh->triangle_instance, std::vector<int>(mesh->triangle_count(), -1));
    EXPECT_EQ(catalog_->load_model(*e), mesh) << "cached";
  }
}

TEST_F(DebianCatalogs, FrontFacesMinusY) {
  // Scopia's chair also has a modelRotation: its backrest (the top quarter of the model) must
  // end up behind the seat, at +y, when the front faces -y.
  const CatalogEntry* chair = find("id", "Scopia#chair");
  ASSERT_NE(chair, nullptr) << "Scopia#chair is not in the Debian catalogs";
  EXPECT_FALSE(chair->model_rotation.isIdentity());
  const auto mesh = catalog_->load_model(*chair);
  expect_placed(*chair, *mesh);
  double y = 0;
  int n = 0;
  for (const Eigen::Vector3f& p : mesh->positions) {
    if (p.z() > 0.75 * chair->height) {
      y += p.y();
      ++n;
    }
  }
  ASSERT_GT(n, 0);
  EXPECT_GT(y / n, 0.25 * chair->depth);
}

TEST_F(DebianCatalogs, TexturedModelSharesCachedTextures) {
  const CatalogEntry* bed = find("id", "Scopia#bed1");
  ASSERT_NE(bed, nullptr) << "Scopia#bed1 is not in the Debian catalogs";
  const auto mesh = catalog_->load_model(*bed);
  std::shared_ptr<const Texture> texture;
  for (const Material& m : mesh->materials)
    if (m.texture) texture = m.texture;
  ASSERT_TRUE(texture);
  EXPECT_GT(texture->width, 0);
  EXPECT_GT(texture->height, 0);
  EXPECT_EQ(texture->rgb.size(), static_cast<size_t>(texture->width) * texture->height * 3);
  EXPECT_EQ(mesh->uvs.size(), mesh->positions.size());
  // The same image asked for directly (with a sloppy path) is the same decoded texture.
  const auto rojiza = FurnitureCatalog::load_texture(bed->archive, "/scopia/./bed1/../bed1\\ROJIZA.jpg");
  bool shared = false;
  for (const Material& m : mesh->materials) shared = shared || m.texture == rojiza;
  EXPECT_TRUE(shared);
}

TEST_F(DebianCatalogs, LoadsTwentyModels) {
  const auto& entries = catalog_->entries();
  const auto start = std::chrono::steady_clock::now();
  size_t loaded = 0;
  for (size_t i = 0; i < entries.size() && loaded < 20; i += entries.size() / 20, ++loaded) {
    const auto mesh = catalog_->load_model(entries[i]);
    expect_placed(entries[i], *mesh);
  }
  std::printf("loading %zu models: %.1f ms\n", loaded,
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
}

TEST(FurnitureCatalog, DefaultFilesAreSortedSh3f) {
  const auto files = FurnitureCatalog::default_files();
  EXPECT_TRUE(std::is_sorted(files.begin(), files.end()));
  for (const auto& f : files) EXPECT_EQ(f.extension(), ".sh3f");
}

TEST(FurnitureCatalog, CorruptArchiveNamesTheFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("qnav_catalog_test_" + std::to_string(std::random_device()()));
  std::filesystem::create_directories(dir);
  const auto file = dir / "x.sh3f";
  {
    std::ofstream out(file, std::ios::binary);
    std::mt19937 rng(42);
    for (int i = 0; i < 4096; ++i) out.put(static_cast<char>(rng()));
  }
  try {
    FurnitureCatalog::load({file});
    ADD_FAILURE() << "no error";
  } catch (const qnav::Error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
  EXPECT_THROW(FurnitureCatalog::load_texture(file, "a.jpg"), qnav::Error);
  EXPECT_THROW(FurnitureCatalog::load({dir / "missing.sh3f"}), qnav::Error);
  std::filesystem::remove_all(dir);
}

TEST(FurnitureCatalog, JarTextures) {
  const std::filesystem::path jar = "/usr/share/sweethome3d/sweethome3d.jar";
  ASSERT_TRUE(std::filesystem::exists(jar)) << "sweethome3d is not installed (scripts/setup.sh installs it)";
  const auto tiles = FurnitureCatalog::load_texture(jar, "com/eteks/sweethome3d/io/resources/textures/beigeTile.jpg");
  ASSERT_TRUE(tiles);
  EXPECT_GT(tiles->width, 0);
  EXPECT_EQ(tiles->rgb.size(), static_cast<size_t>(tiles->width) * tiles->height * 3);
  try {
    FurnitureCatalog::load_texture(jar, "no/such/texture.jpg");
    ADD_FAILURE() << "no error";
  } catch (const qnav::Error& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/texture.jpg"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(jar.string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace qnav::sim

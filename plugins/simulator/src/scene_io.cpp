// Scenes on disk: a standard glTF binary (y up, as glTF requires) with one mesh per instance
// and material, plus a JSON list of instances in qnav's z-up world frame.
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "qnav/error.hpp"
#include "qnav/sim/scene.hpp"

namespace qnav::sim {

using nlohmann::json;
namespace fs = std::filesystem;

Eigen::AlignedBox3d Scene::bounds() const {
  const Eigen::AlignedBox3f b = mesh.bounds();
  return Eigen::AlignedBox3d(b.min().cast<double>(), b.max().cast<double>());
}

std::vector<ObjectInstance> Scene::objects() const {
  std::vector<ObjectInstance> out;
  for (const auto& i : instances) out.push_back(i.object);
  return out;
}

namespace {

// qnav z-up <-> glTF y-up: (x, y, z) -> (x, z, -y), a proper rotation.
aiVector3D to_gltf(const Eigen::Vector3f& p) { return aiVector3D(p.x(), p.z(), -p.y()); }
Eigen::Vector3f from_y_up(const aiVector3D& p) { return Eigen::Vector3f(p.x, -p.z, p.y); }

std::string encode_png(const Texture& t) {
  const cv::Mat rgb(t.height, t.width, CV_8UC3, const_cast<std::uint8_t*>(t.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<uchar> buf;
  cv::imencode(".png", bgr, buf);
  return std::string(buf.begin(), buf.end());
}

// A texture, or null when the file holds no readable image (the material keeps its colour).
std::shared_ptr<const Texture> decode_or_null(const std::string& bytes, const std::string& name) {
  try {
    return decode_texture(bytes, name);
  } catch (const Error&) {
    return nullptr;
  }
}

json box_json(const Eigen::AlignedBox3d& b) {
  return {{"min", {b.min().x(), b.min().y(), b.min().z()}}, {"max", {b.max().x(), b.max().y(), b.max().z()}}};
}

}  // namespace

void save_scene(const Scene& scene, const fs::path& dir) {
  fs::create_directories(dir);
  const TriMesh& m = scene.mesh;
  m.validate("scene " + scene.id);
  // One glTF mesh per (instance, material).
  std::map<std::pair<int, int>, std::vector<size_t>> groups;
  for (size_t t = 0; t < m.triangles.size(); ++t) groups[{m.triangle_instance[t], m.triangle_material[t]}].push_back(t);

  // Textures are embedded as PNG; materials sharing a texture share the image.
  std::map<const Texture*, int> texture_index;
  std::vector<const Texture*> textures;
  for (const auto& mat : m.materials)
    if (mat.texture && !texture_index.count(mat.texture.get())) {
      texture_index[mat.texture.get()] = static_cast<int>(textures.size());
      textures.push_back(mat.texture.get());
    }

  auto* ai = new aiScene();  // owned below; aiScene's destructor frees everything it points to
  std::unique_ptr<aiScene> owner(ai);
  ai->mRootNode = new aiNode("scene");
  ai->mNumMaterials = static_cast<unsigned>(m.materials.size());
  ai->mMaterials = new aiMaterial*[ai->mNumMaterials];
  for (size_t i = 0; i < m.materials.size(); ++i) {
    auto* mat = new aiMaterial();
    const aiString name(m.materials[i].name);
    mat->AddProperty(&name, AI_MATKEY_NAME);
    const aiColor3D diffuse(m.materials[i].diffuse.x(), m.materials[i].diffuse.y(), m.materials[i].diffuse.z());
    mat->AddProperty(&diffuse, 1, AI_MATKEY_COLOR_DIFFUSE);
    const aiColor4D base(diffuse.r, diffuse.g, diffuse.b, 1.0f);
    mat->AddProperty(&base, 1, AI_MATKEY_BASE_COLOR);
    if (m.materials[i].texture) {
      const aiString path("*" + std::to_string(texture_index[m.materials[i].texture.get()]));
      mat->AddProperty(&path, AI_MATKEY_TEXTURE_DIFFUSE(0));
      mat->AddProperty(&path, AI_MATKEY_TEXTURE(aiTextureType_BASE_COLOR, 0));
    }
    ai->mMaterials[i] = mat;
  }
  ai->mNumTextures = static_cast<unsigned>(textures.size());
  ai->mTextures = ai->mNumTextures ? new aiTexture*[ai->mNumTextures] : nullptr;
  for (size_t i = 0; i < textures.size(); ++i) {
    const std::string png = encode_png(*textures[i]);
    auto* tex = new aiTexture();
    tex->mWidth = static_cast<unsigned>(png.size());
    tex->mHeight = 0;  // compressed
    std::strcpy(tex->achFormatHint, "png");
    tex->pcData = reinterpret_cast<aiTexel*>(new char[png.size()]);
    std::memcpy(tex->pcData, png.data(), png.size());
    tex->mFilename = aiString(textures[i]->name);
    ai->mTextures[i] = tex;
  }
  ai->mNumMeshes = static_cast<unsigned>(groups.size());
  ai->mMeshes = new aiMesh*[ai->mNumMeshes];
  // One node per mesh: the glTF exporter turns the meshes of one node into the primitives of
  // one glTF mesh named after the first, which would lose every instance_<id> name.
  ai->mRootNode->mNumChildren = ai->mNumMeshes;
  ai->mRootNode->mChildren = new aiNode*[ai->mNumMeshes];
  unsigned mi = 0;
  for (const auto& [key, tris] : groups) {
    auto* mesh = new aiMesh();
    mesh->mName = aiString(key.first >= 0 ? "instance_" + std::to_string(key.first) : std::string("structure"));
    mesh->mMaterialIndex = static_cast<unsigned>(key.second);
    mesh->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    mesh->mNumVertices = static_cast<unsigned>(3 * tris.size());
    mesh->mVertices = new aiVector3D[mesh->mNumVertices];
    const bool uv = !m.uvs.empty();
    if (uv) {
      mesh->mTextureCoords[0] = new aiVector3D[mesh->mNumVertices];
      mesh->mNumUVComponents[0] = 2;
    }
    mesh->mNumFaces = static_cast<unsigned>(tris.size());
    mesh->mFaces = new aiFace[mesh->mNumFaces];
    for (size_t k = 0; k < tris.size(); ++k) {
      aiFace& f = mesh->mFaces[k];
      f.mNumIndices = 3;
      f.mIndices = new unsigned[3];
      for (int j = 0; j < 3; ++j) {
        const int v = m.triangles[tris[k]][j];
        const unsigned out = static_cast<unsigned>(3 * k + j);
        mesh->mVertices[out] = to_gltf(m.positions[v]);
        if (uv) mesh->mTextureCoords[0][out] = aiVector3D(m.uvs[v].x(), m.uvs[v].y(), 0);
        f.mIndices[j] = out;
      }
    }
    ai->mMeshes[mi] = mesh;
    auto* node = new aiNode(mesh->mName.C_Str());
    node->mParent = ai->mRootNode;
    node->mNumMeshes = 1;
    node->mMeshes = new unsigned[1]{mi};
    ai->mRootNode->mChildren[mi] = node;
    ++mi;
  }
  const fs::path glb = dir / (scene.id + ".glb");
  Assimp::Exporter exporter;
  if (exporter.Export(ai, "glb2", glb.string()) != AI_SUCCESS)
    throw Error(glb.string() + ": cannot write GLB: " + exporter.GetErrorString());

  json j{{"scene_id", scene.id}, {"mesh", glb.filename().string()}, {"up_axis", "y"},
         {"floor_z", scene.floor_z}, {"ceiling_height", scene.ceiling_height}};
  j["lights"] = json::array();
  for (const auto& l : scene.lights) j["lights"].push_back({l.x(), l.y(), l.z()});
  j["rooms"] = json::array();
  for (const auto& r : scene.rooms)
    j["rooms"].push_back({{"type", r.type},
                          {"min", {r.footprint.min().x(), r.footprint.min().y()}},
                          {"max", {r.footprint.max().x(), r.footprint.max().y()}}});
  j["instances"] = json::array();
  for (const auto& i : scene.instances)
    j["instances"].push_back({{"id", i.object.id},
                              {"category", i.object.category},
                              {"model", i.object.model},
                              {"name", i.name},
                              {"room", i.room},
                              {"box", box_json(i.object.box)}});
  std::ofstream(dir / (scene.id + ".json")) << j.dump(1) << "\n";
}

Scene load_scene(const fs::path& mesh_file, const fs::path& instances_json) {
  Scene scene;
  std::ifstream in(instances_json);
  if (!in) throw Error(instances_json.string() + ": cannot open the instance list");
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    throw Error(instances_json.string() + ": not valid JSON: " + e.what());
  }
  std::string up = "y";
  try {
    scene.id = j.value("scene_id", mesh_file.stem().string());
    up = j.value("up_axis", std::string("y"));
    scene.floor_z = j.value("floor_z", 0.0);
    scene.ceiling_height = j.value("ceiling_height", 2.7);
    if (j.contains("lights"))
      for (const auto& l : j.at("lights")) scene.lights.emplace_back(l.at(0).get<float>(), l.at(1).get<float>(), l.at(2).get<float>());
    if (j.contains("rooms"))
      for (const auto& r : j.at("rooms"))
        scene.rooms.push_back({r.at("type").get<std::string>(),
                               Eigen::AlignedBox2d(Eigen::Vector2d(r.at("min").at(0).get<double>(), r.at("min").at(1).get<double>()),
                                                   Eigen::Vector2d(r.at("max").at(0).get<double>(), r.at("max").at(1).get<double>()))});
    for (const auto& i : j.at("instances")) {
      SceneInstance s;
      s.object.id = i.at("id").get<int>();
      s.object.category = i.at("category").get<std::string>();
      s.object.model = i.value("model", std::string());
      s.name = i.value("name", s.object.category);
      s.room = i.value("room", -1);
      const auto& b = i.at("box");
      s.object.box = Eigen::AlignedBox3d(
          Eigen::Vector3d(b.at("min").at(0).get<double>(), b.at("min").at(1).get<double>(), b.at("min").at(2).get<double>()),
          Eigen::Vector3d(b.at("max").at(0).get<double>(), b.at("max").at(1).get<double>(), b.at("max").at(2).get<double>()));
      if (s.object.box.isEmpty())
        throw Error(instances_json.string() + ": instance " + std::to_string(s.object.id) + " has an empty box");
      scene.instances.push_back(s);
    }
  } catch (const json::exception& e) {
    throw Error(instances_json.string() + ": " + e.what());
  }
  if (up != "y" && up != "z") throw Error(instances_json.string() + ": up_axis must be \"y\" or \"z\", not \"" + up + "\"");

  Assimp::Importer importer;
  // Pre-transform without joining meshes that share a material: each keeps its instance name.
  importer.SetPropertyBool(AI_CONFIG_PP_PTV_KEEP_HIERARCHY, true);
  const aiScene* ai = importer.ReadFile(mesh_file.string(), aiProcess_Triangulate | aiProcess_PreTransformVertices |
                                                                aiProcess_JoinIdenticalVertices | aiProcess_FindInvalidData);
  if (!ai || !ai->mRootNode || ai->mNumMeshes == 0)
    throw Error(mesh_file.string() + ": cannot read mesh: " + importer.GetErrorString());
  TriMesh& m = scene.mesh;
  std::map<std::string, std::shared_ptr<const Texture>> loaded;
  for (unsigned i = 0; i < ai->mNumMaterials; ++i) {
    Material mat;
    aiColor3D d(0.8f, 0.8f, 0.8f);
    ai->mMaterials[i]->Get(AI_MATKEY_COLOR_DIFFUSE, d);
    mat.diffuse = Eigen::Vector3f(d.r, d.g, d.b);
    aiString name;
    if (ai->mMaterials[i]->Get(AI_MATKEY_NAME, name) == AI_SUCCESS) mat.name = name.C_Str();
    aiString path;
    if (ai->mMaterials[i]->GetTexture(aiTextureType_DIFFUSE, 0, &path) == AI_SUCCESS ||
        ai->mMaterials[i]->GetTexture(aiTextureType_BASE_COLOR, 0, &path) == AI_SUCCESS) {
      const std::string p = path.C_Str();
      if (!loaded.count(p)) {
        if (const aiTexture* t = ai->GetEmbeddedTexture(p.c_str())) {
          loaded[p] = t->mHeight == 0
                          ? decode_or_null(std::string(reinterpret_cast<const char*>(t->pcData), t->mWidth), p)
                          : nullptr;
        } else {
          std::ifstream file(mesh_file.parent_path() / p, std::ios::binary);
          std::stringstream bytes;
          bytes << file.rdbuf();
          loaded[p] = file ? decode_or_null(bytes.str(), p) : nullptr;
        }
      }
      mat.texture = loaded[p];
    }
    m.materials.push_back(mat);
  }
  if (m.materials.empty()) m.materials.push_back(Material{});
  bool any_uv = false;
  for (unsigned i = 0; i < ai->mNumMeshes; ++i) any_uv |= ai->mMeshes[i]->HasTextureCoords(0);
  for (unsigned i = 0; i < ai->mNumMeshes; ++i) {
    const aiMesh* mesh = ai->mMeshes[i];
    const std::string name = mesh->mName.C_Str();
    int instance = -1;
    if (name.rfind("instance_", 0) == 0) {
      try {
        instance = std::stoi(name.substr(9));
      } catch (const std::exception&) {
        instance = -1;
      }
    }
    const int base = static_cast<int>(m.positions.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      m.positions.push_back(up == "y" ? from_y_up(p) : Eigen::Vector3f(p.x, p.y, p.z));
      if (any_uv)
        m.uvs.push_back(mesh->HasTextureCoords(0)
                            ? Eigen::Vector2f(mesh->mTextureCoords[0][v].x, mesh->mTextureCoords[0][v].y)
                            : Eigen::Vector2f::Zero());
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no surface
      m.triangles.emplace_back(base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                               base + static_cast<int>(face.mIndices[2]));
      m.triangle_material.push_back(std::min<int>(static_cast<int>(mesh->mMaterialIndex), static_cast<int>(m.materials.size()) - 1));
      m.triangle_instance.push_back(instance);
    }
  }
  if (m.triangles.empty()) throw Error(mesh_file.string() + ": the mesh has no triangles");
  m.validate(mesh_file.string());
  // Scans without lights get a grid of lights under the ceiling.
  if (scene.lights.empty()) {
    const Eigen::AlignedBox3d b = scene.bounds();
    for (double x = b.min().x() + 2.0; x < b.max().x(); x += 4.0)
      for (double y = b.min().y() + 2.0; y < b.max().y(); y += 4.0)
        scene.lights.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(b.max().z() - 0.3));
  }
  return scene;
}

}  // namespace qnav::sim

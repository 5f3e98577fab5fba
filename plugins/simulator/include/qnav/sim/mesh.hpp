#pragma once
// Triangle meshes of the simulator: scene geometry with materials, textures and, per triangle,
// the object instance it belongs to (-1 for walls, floors and ceilings).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

namespace qnav::sim {

// An 8-bit RGB texture; sampled with wrap-around (floors and walls repeat their tiles).
struct Texture {
  std::string name;
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3, row 0 at the top of the image
};

struct Material {
  std::string name;
  Eigen::Vector3f diffuse = Eigen::Vector3f(0.8f, 0.8f, 0.8f);  // linear RGB in [0, 1]
  std::shared_ptr<const Texture> texture;                          // null: plain diffuse colour
};

struct TriMesh {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector2f> uvs;          // one per position, or empty
  std::vector<Eigen::Vector3i> triangles;    // indices into positions
  std::vector<int> triangle_material;        // one per triangle, index into materials
  std::vector<int> triangle_instance;        // one per triangle: instance id, -1 = structure
  std::vector<Material> materials;

  size_t triangle_count() const { return triangles.size(); }
  Eigen::AlignedBox3f bounds() const;
  // Appends `other` transformed by `pose`, tagging its triangles with `instance_id`.
  void append(const TriMesh& other, const Eigen::Affine3f& pose, int instance_id);
  // Applies `t` to every position in place.
  void transform(const Eigen::Affine3f& t);
  // Throws qnav::Error naming `what` if indices, materials or counts are inconsistent or any
  // position is not finite (a corrupt model must not reach the renderer).
  void validate(const std::string& what) const;
};

// Decodes a JPEG or PNG (any format OpenCV reads) into an RGB texture, ignoring EXIF
// orientation as Sweet Home 3D does. Throws qnav::Error naming `name` when it cannot.
std::shared_ptr<const Texture> decode_texture(const std::string& bytes, const std::string& name);

}  // namespace qnav::sim

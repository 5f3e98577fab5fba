// TriMesh helpers. validate() is the gate between untrusted model files and the renderer, so it
// checks every index rather than trusting the loader that produced the mesh.
#include "qnav/sim/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "qnav/error.hpp"

namespace qnav::sim {

Eigen::AlignedBox3f TriMesh::bounds() const {
  Eigen::AlignedBox3f box;
  box.setEmpty();  // explicit: an empty mesh must report an empty box, not a box at the origin
  for (const Eigen::Vector3f& p : positions) box.extend(p);
  return box;
}

void TriMesh::append(const TriMesh& other, const Eigen::Affine3f& pose, int instance_id) {
  const int vertex_offset = static_cast<int>(positions.size());
  const int material_offset = static_cast<int>(materials.size());
  const bool had_vertices = !positions.empty();

  // The result has UVs when either part has them; the part without gets zeros so that uvs stays
  // either empty or one per position.
  const bool want_uvs = !uvs.empty() || !other.uvs.empty();
  if (want_uvs && uvs.empty() && had_vertices) uvs.assign(positions.size(), Eigen::Vector2f::Zero());

  positions.reserve(positions.size() + other.positions.size());
  for (const Eigen::Vector3f& p : other.positions) positions.push_back(pose * p);
  if (want_uvs) {
    if (other.uvs.empty()) {
      uvs.resize(positions.size(), Eigen::Vector2f::Zero());
    } else {
      uvs.insert(uvs.end(), other.uvs.begin(), other.uvs.end());
    }
  }

  // Triangles without an instance tag so far belong to the structure (-1), which keeps
  // triangle_instance aligned with triangles before the new ones are tagged.
  triangle_instance.resize(triangles.size(), -1);

  const Eigen::Vector3i offset = Eigen::Vector3i::Constant(vertex_offset);
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const Eigen::Vector3i& t : other.triangles) triangles.push_back(t + offset);
  for (int m : other.triangle_material) triangle_material.push_back(m + material_offset);
  triangle_instance.resize(triangles.size(), instance_id);
  materials.insert(materials.end(), other.materials.begin(), other.materials.end());
}

void TriMesh::transform(const Eigen::Affine3f& t) {
  for (Eigen::Vector3f& p : positions) p = t * p;
}

namespace {

[[noreturn]] void fail(const std::string& what, const std::string& detail) {
  throw Error("invalid mesh '" + what + "': " + detail);
}

}  // namespace

void TriMesh::validate(const std::string& what) const {
  const size_t n_vertices = positions.size();
  const size_t n_triangles = triangles.size();
  if (!uvs.empty() && uvs.size() != n_vertices)
    fail(what, std::to_string(uvs.size()) + " uvs for " + std::to_string(n_vertices) + " positions");
  if (triangle_material.size() != n_triangles)
    fail(what, std::to_string(triangle_material.size()) + " triangle materials for " +
                   std::to_string(n_triangles) + " triangles");
  if (triangle_instance.size() != n_triangles)
    fail(what, std::to_string(triangle_instance.size()) + " triangle instances for " +
                   std::to_string(n_triangles) + " triangles");

  for (size_t i = 0; i < n_vertices; ++i) {
    if (!positions[i].allFinite()) {
      std::ostringstream os;
      os << "position " << i << " is not finite (" << positions[i].transpose() << ")";
      fail(what, os.str());
    }
  }
  for (size_t i = 0; i < uvs.size(); ++i) {
    if (!uvs[i].allFinite()) {
      std::ostringstream os;
      os << "uv " << i << " is not finite (" << uvs[i].transpose() << ")";
      fail(what, os.str());
    }
  }
  for (size_t i = 0; i < n_triangles; ++i) {
    for (int k = 0; k < 3; ++k) {
      const int v = triangles[i][k];
      if (v < 0 || static_cast<size_t>(v) >= n_vertices)
        fail(what, "triangle " + std::to_string(i) + " vertex index " + std::to_string(v) +
                       " out of range [0, " + std::to_string(n_vertices) + ")");
    }
    const int m = triangle_material[i];
    if (m < 0 || static_cast<size_t>(m) >= materials.size())
      fail(what, "triangle " + std::to_string(i) + " material index " + std::to_string(m) +
                     " out of range [0, " + std::to_string(materials.size()) + ")");
    if (triangle_instance[i] < -1)
      fail(what, "triangle " + std::to_string(i) + " instance id " + std::to_string(triangle_instance[i]) +
                     " is below -1");
  }
  for (size_t i = 0; i < materials.size(); ++i) {
    const Material& mat = materials[i];
    if (!mat.diffuse.allFinite())
      fail(what, "material " + std::to_string(i) + " '" + mat.name + "' has a non-finite diffuse colour");
    if (!mat.texture) continue;
    const Texture& tex = *mat.texture;
    const size_t expected = static_cast<size_t>(std::max(tex.width, 0)) * static_cast<size_t>(std::max(tex.height, 0)) * 3;
    if (tex.width <= 0 || tex.height <= 0 || tex.rgb.size() != expected)
      fail(what, "material " + std::to_string(i) + " '" + mat.name + "' texture '" + tex.name + "' is " +
                     std::to_string(tex.width) + "x" + std::to_string(tex.height) + " with " +
                     std::to_string(tex.rgb.size()) + " bytes");
  }
}

}  // namespace qnav::sim

#include "mesh_builder.hpp"

namespace qnav::sim {

int add_material(TriMesh& mesh, const std::string& name, const Eigen::Vector3f& colour,
                 std::shared_ptr<const Texture> texture) {
  for (size_t i = 0; i < mesh.materials.size(); ++i)
    if (mesh.materials[i].name == name) return static_cast<int>(i);
  Material m;
  m.name = name;
  m.diffuse = colour;
  m.texture = std::move(texture);
  mesh.materials.push_back(m);
  return static_cast<int>(mesh.materials.size()) - 1;
}

namespace {
void add_quad(TriMesh& mesh, const Eigen::Vector3f (&p)[4], const Eigen::Vector2f (&uv)[4], int material, int instance) {
  const int base = static_cast<int>(mesh.positions.size());
  if (mesh.uvs.size() != mesh.positions.size()) mesh.uvs.resize(mesh.positions.size(), Eigen::Vector2f::Zero());
  for (int i = 0; i < 4; ++i) {
    mesh.positions.push_back(p[i]);
    mesh.uvs.push_back(uv[i]);
  }
  mesh.triangles.emplace_back(base, base + 1, base + 2);
  mesh.triangles.emplace_back(base, base + 2, base + 3);
  for (int k = 0; k < 2; ++k) {
    mesh.triangle_material.push_back(material);
    mesh.triangle_instance.push_back(instance);
  }
}
}  // namespace

void add_box(TriMesh& mesh, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, int material, float tile,
             int instance) {
  const float x0 = lo.x(), y0 = lo.y(), z0 = lo.z(), x1 = hi.x(), y1 = hi.y(), z1 = hi.z();
  auto uv = [tile](float a, float b) { return Eigen::Vector2f(a / tile, b / tile); };
  using V = Eigen::Vector3f;
  // Six faces, counter-clockwise seen from outside; UVs follow the face's two world axes.
  add_quad(mesh, {V(x0, y0, z0), V(x1, y0, z0), V(x1, y0, z1), V(x0, y0, z1)},
           {uv(x0, z0), uv(x1, z0), uv(x1, z1), uv(x0, z1)}, material, instance);  // -y
  add_quad(mesh, {V(x1, y1, z0), V(x0, y1, z0), V(x0, y1, z1), V(x1, y1, z1)},
           {uv(x1, z0), uv(x0, z0), uv(x0, z1), uv(x1, z1)}, material, instance);  // +y
  add_quad(mesh, {V(x0, y1, z0), V(x0, y0, z0), V(x0, y0, z1), V(x0, y1, z1)},
           {uv(y1, z0), uv(y0, z0), uv(y0, z1), uv(y1, z1)}, material, instance);  // -x
  add_quad(mesh, {V(x1, y0, z0), V(x1, y1, z0), V(x1, y1, z1), V(x1, y0, z1)},
           {uv(y0, z0), uv(y1, z0), uv(y1, z1), uv(y0, z1)}, material, instance);  // +x
  add_quad(mesh, {V(x0, y0, z1), V(x1, y0, z1), V(x1, y1, z1), V(x0, y1, z1)},
           {uv(x0, y0), uv(x1, y0), uv(x1, y1), uv(x0, y1)}, material, instance);  // top
  add_quad(mesh, {V(x0, y1, z0), V(x1, y1, z0), V(x1, y0, z0), V(x0, y0, z0)},
           {uv(x0, y1), uv(x1, y1), uv(x1, y0), uv(x0, y0)}, material, instance);  // bottom
}

void add_horizontal_quad(TriMesh& mesh, const Eigen::Vector2f& lo, const Eigen::Vector2f& hi, float z, bool up,
                         int material, float tile) {
  using V = Eigen::Vector3f;
  auto uv = [tile](float a, float b) { return Eigen::Vector2f(a / tile, b / tile); };
  if (up)
    add_quad(mesh, {V(lo.x(), lo.y(), z), V(hi.x(), lo.y(), z), V(hi.x(), hi.y(), z), V(lo.x(), hi.y(), z)},
             {uv(lo.x(), lo.y()), uv(hi.x(), lo.y()), uv(hi.x(), hi.y()), uv(lo.x(), hi.y())}, material, -1);
  else
    add_quad(mesh, {V(lo.x(), hi.y(), z), V(hi.x(), hi.y(), z), V(hi.x(), lo.y(), z), V(lo.x(), lo.y(), z)},
             {uv(lo.x(), hi.y()), uv(hi.x(), hi.y()), uv(hi.x(), lo.y()), uv(lo.x(), lo.y())}, material, -1);
}

}  // namespace qnav::sim

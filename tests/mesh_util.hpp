#pragma once
// Hand-built scene geometry for the simulator and mapping tests.
#include "qnav/sim/mesh.hpp"

namespace qnav::test {

// Appends an axis-aligned box (12 triangles) tagged `instance` with material `material`.
inline void add_box(sim::TriMesh& m, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, int instance = -1,
                    int material = 0) {
  const int base = static_cast<int>(m.positions.size());
  for (int k = 0; k < 8; ++k)
    m.positions.emplace_back(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
  // Two triangles per face, as corner indices (bit 0 = x, bit 1 = y, bit 2 = z).
  const int faces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
  for (const auto& f : faces) {
    m.triangles.emplace_back(base + f[0], base + f[1], base + f[2]);
    m.triangles.emplace_back(base + f[0], base + f[2], base + f[3]);
    for (int t = 0; t < 2; ++t) {
      m.triangle_material.push_back(material);
      m.triangle_instance.push_back(instance);
    }
  }
}

}  // namespace qnav::test

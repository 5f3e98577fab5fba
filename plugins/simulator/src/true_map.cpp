#include "qnav/sim/true_map.hpp"

#include <algorithm>
#include <cmath>

#include "qnav/sim/parallel_ranges.hpp"

namespace qnav::sim {

TrueMap::TrueMap(const Scene& scene, const Renderer& renderer, const TrueMapOptions& o)
    : min_clearance_(static_cast<float>(o.clearance)) {
  const Eigen::AlignedBox3d b = scene.bounds();
  grid_.resolution = o.resolution;
  grid_.origin = b.min() - Eigen::Vector3d::Constant(o.resolution);
  grid_.dims = ((b.sizes().array() + 2 * o.resolution) / o.resolution).ceil().cast<int>();
  clearance_.assign(grid_.size(), 0.0f);
  const float cap = static_cast<float>(o.clearance + 0.2);
  const double floor_z = scene.floor_z;
  // One nearest-surface query per voxel centre (Embree point queries, both cores).
  auto work = [&](size_t from, size_t to) {
    for (size_t i = from; i < to; ++i) {
      const Eigen::Vector3d c = grid_.center(grid_.cell(i));
      if (c.z() < floor_z + o.min_height || c.z() > b.max().z() - o.min_height) continue;  // below floor level etc.
      clearance_[i] = renderer.distance(c.cast<float>(), cap);
    }
  };
  const size_t n = grid_.size();
  parallel_ranges(n, 2, work);

  // Top-down picture: floor where the column is flyable somewhere, dark where something stands
  // at flying height (0.3-2.0 m), walls black.
  const int W = grid_.dims.x(), H = grid_.dims.y();
  const int scale = 2;
  top_down_.resolution = o.resolution / scale;
  top_down_.origin = grid_.origin.head<2>();
  top_down_.image = ImageRGB(W * scale, H * scale, 255);
  const float occupied = static_cast<float>(0.5 * o.resolution * std::sqrt(3.0));
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      int blocked = 0, flyable = 0, inside = 0;
      for (int z = 0; z < grid_.dims.z(); ++z) {
        const Eigen::Vector3i c(x, y, z);
        const double h = grid_.center(c).z() - floor_z;
        if (h < 0.3 || h > 2.0) continue;
        ++inside;
        const float d = clearance_[grid_.index(c)];
        if (d < occupied) ++blocked;
        if (d >= min_clearance_) ++flyable;
      }
      std::uint8_t shade = 255;
      if (inside == 0) shade = 255;
      else if (blocked == inside) shade = 40;      // wall
      else if (blocked > 0) shade = 150;          // furniture at flying height
      else if (flyable > 0) shade = 235;          // open floor
      else shade = 200;                           // too tight to fly
      for (int sy = 0; sy < scale; ++sy)
        for (int sx = 0; sx < scale; ++sx) {
          std::uint8_t* p = top_down_.image.at(x * scale + sx, (H - 1 - y) * scale + (scale - 1 - sy));
          p[0] = p[1] = p[2] = shade;
        }
    }
}

std::vector<Eigen::Vector3d> TrueMap::free_space_from(const Eigen::Vector3d& from) const {
  std::vector<Eigen::Vector3d> out;
  // A voxel is free space when no surface is within half its diagonal of its centre.
  const float inside = static_cast<float>(0.5 * grid_.resolution * std::sqrt(3.0));
  Eigen::Vector3i start = grid_.cell_of(from);
  if (!grid_.contains(start)) return out;
  std::vector<char> seen(grid_.size(), 0);
  std::vector<Eigen::Vector3i> stack{start};
  seen[grid_.index(start)] = 1;
  static const Eigen::Vector3i n6[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  while (!stack.empty()) {
    const Eigen::Vector3i c = stack.back();
    stack.pop_back();
    if (clearance_[grid_.index(c)] < inside && c != start) continue;
    if (clearance_[grid_.index(c)] >= inside) out.push_back(grid_.center(c));
    for (const auto& d : n6) {
      const Eigen::Vector3i n = c + d;
      if (!grid_.contains(n) || seen[grid_.index(n)]) continue;
      seen[grid_.index(n)] = 1;
      stack.push_back(n);
    }
  }
  return out;
}

size_t TrueMap::free_count() const {
  size_t n = 0;
  for (float c : clearance_) n += c >= min_clearance_;
  return n;
}

GoalRegion make_goal_region(const TrueMap& map, const Renderer& renderer, const ObjectInstance& inst,
                            double success_distance, double vfov_deg) {
  GoalRegion region;
  region.instance = inst.id;
  const GridShape& g = map.grid();
  const Eigen::AlignedBox3d grown(inst.box.min() - Eigen::Vector3d::Constant(success_distance),
                                  inst.box.max() + Eigen::Vector3d::Constant(success_distance));
  const Eigen::Vector3i lo = g.cell_of(grown.min()).cwiseMax(0), hi = g.cell_of(grown.max()).cwiseMin(g.dims - Eigen::Vector3i::Ones());
  // Sample points on the instance: centre, face centres and corners pulled 15% inwards.
  std::vector<Eigen::Vector3f> targets;
  const Eigen::Vector3d c = inst.box.center(), h = 0.85 * 0.5 * inst.box.sizes();
  targets.push_back(c.cast<float>());
  for (int axis = 0; axis < 3; ++axis)
    for (int s : {-1, 1}) {
      Eigen::Vector3d p = c;
      p[axis] += s * h[axis];
      targets.push_back(p.cast<float>());
    }
  for (int k = 0; k < 8; ++k)
    targets.push_back((c + Eigen::Vector3d((k & 1 ? 1 : -1) * h.x(), (k & 2 ? 1 : -1) * h.y(), (k & 4 ? 1 : -1) * h.z()))
                          .cast<float>());
  const double max_elev = 0.5 * vfov_deg * M_PI / 180.0 - 0.05;
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const Eigen::Vector3i cell(x, y, z);
        if (!map.free(cell)) continue;
        const Eigen::Vector3d p = g.center(cell);
        if (inst.box.exteriorDistance(p) > success_distance) continue;
        int seen = 0;
        for (const auto& t : targets) {
          const Eigen::Vector3f d = t - p.cast<float>();
          const float len = d.norm();
          if (len < 1e-3f) continue;
          if (std::abs(std::asin(d.z() / len)) > max_elev) continue;  // outside the vertical FOV of a level camera
          if (renderer.cast_instance(p.cast<float>(), d / len, len + 0.5f) == inst.id) ++seen;
        }
        if (seen >= 3) region.cells.push_back(cell);
      }
  if (!region.cells.empty()) region.field = distance_field(g, region.cells, map.passable());
  return region;
}

}  // namespace qnav::sim

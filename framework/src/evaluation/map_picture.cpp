#include "qnav/evaluation/map_picture.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "qnav/mapping/voxel_traversal.hpp"
#include "qnav/memory/memory_graph.hpp"

namespace qnav {

namespace {

// Height colour ramp (blue -> cyan -> green -> yellow -> red), as occupancy viewers use.
Eigen::Vector3d height_colour(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const double r = std::clamp(1.5 - std::abs(4 * t - 3), 0.0, 1.0);
  const double g = std::clamp(1.5 - std::abs(4 * t - 2), 0.0, 1.0);
  const double b = std::clamp(1.5 - std::abs(4 * t - 1), 0.0, 1.0);
  return {r, g, b};
}

// Entry and exit of a ray through a box (slab test); false when it misses.
bool clip(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::AlignedBox3d& b, double& t0, double& t1) {
  t0 = 0.0;
  t1 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12) {
      if (o[i] < b.min()[i] || o[i] > b.max()[i]) return false;
      continue;
    }
    double a = (b.min()[i] - o[i]) / d[i], c = (b.max()[i] - o[i]) / d[i];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
  }
  return t0 <= t1;
}

template <class Project>
void draw_memory(cv::Mat& m, const MemoryGraph& memory, const Project& project) {
  const auto& obs = memory.observations();
  for (const auto& e : memory.object_edges())
    cv::line(m, project(memory.objects()[e.object].box.center()), project(obs[e.observation].position),
             cv::Scalar(235, 200, 170), 1, cv::LINE_AA);
  for (const auto& [a, b] : memory.temporal_edges())
    cv::line(m, project(obs[a].position), project(obs[b].position), cv::Scalar(200, 90, 30), 1, cv::LINE_AA);
  for (const auto& n : obs) cv::circle(m, project(n.position), 3, cv::Scalar(200, 90, 30), cv::FILLED, cv::LINE_AA);
  static const int edges[12][2] = {{0, 1}, {0, 2}, {1, 3}, {2, 3}, {4, 5}, {4, 6}, {5, 7}, {6, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  for (const auto& n : memory.objects()) {
    const double s = std::clamp(memory.goal_similarity(n), 0.0, 1.0);
    // BGR: grey for unlike the goal, through orange, to red for like it.
    const cv::Scalar colour(120 * (1 - s), 120 + 40 * s - 140 * s * s, 120 + 135 * s);
    cv::Point2d c[8];
    for (int k = 0; k < 8; ++k) c[k] = project(n.box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
    for (const auto& e : edges) cv::line(m, c[e[0]], c[e[1]], colour, s > 0.6 ? 2 : 1, cv::LINE_AA);
    if (s > 0.6)
      cv::putText(m, n.label, project(n.box.max()) + cv::Point2d(3, -3), cv::FONT_HERSHEY_SIMPLEX, 0.4, colour, 1,
                  cv::LINE_AA);
  }
}

}  // namespace

ImageRGB draw_map_picture(const OccupancyMap& map, const std::vector<ActionNode>& nodes, int chosen,
                          const std::vector<Eigen::Vector3d>& path, const Pose& pose, const MapPictureOptions& o,
                          const MemoryGraph* memory, const std::vector<Viewpoint>* tour) {
  ImageRGB img(o.width, o.height, 255);
  Eigen::AlignedBox3d box = map.known_bounds();
  for (const auto& n : nodes) box.extend(n.viewpoint.position);
  if (tour)
    for (const auto& v : *tour) box.extend(v.position);
  box.extend(pose.position);
  if (box.isEmpty()) return img;
  // The ceiling cut (world z) applies only when it leaves something to see.
  if (o.cut_height > box.min().z() + 0.3) box.max().z() = std::min(box.max().z(), o.cut_height);
  const double res = map.resolution();
  // Orthographic camera looking along `d`, framing the box.
  const double el = o.elevation_deg * M_PI / 180, az = o.azimuth_deg * M_PI / 180;
  const Eigen::Vector3d d(-std::cos(el) * std::cos(az), -std::cos(el) * std::sin(az), -std::sin(el));
  const Eigen::Vector3d right = d.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d up = right.cross(d).normalized();
  double umin = 1e18, umax = -1e18, vmin = 1e18, vmax = -1e18;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d c = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)) - box.center();
    umin = std::min(umin, c.dot(right));
    umax = std::max(umax, c.dot(right));
    vmin = std::min(vmin, c.dot(up));
    vmax = std::max(vmax, c.dot(up));
  }
  const double scale = 1.05 * std::max((umax - umin) / o.width, (vmax - vmin) / o.height);  // metres per pixel
  const Eigen::Vector3d centre = box.center() + right * 0.5 * (umin + umax) + up * 0.5 * (vmin + vmax);
  const double back = box.sizes().norm() + 1.0;
  auto ray_origin = [&](double u, double v) {
    return Eigen::Vector3d(centre + right * ((u - 0.5 * o.width) * scale) + up * ((0.5 * o.height - v) * scale) - d * back);
  };
  const Eigen::Vector3d light = Eigen::Vector3d(0.4, 0.3, 1.0).normalized();
  const double zlo = box.min().z(), zhi = box.max().z();
  for (int v = 0; v < o.height; ++v)
    for (int u = 0; u < o.width; ++u) {
      const Eigen::Vector3d ro = ray_origin(u + 0.5, v + 0.5);
      double t0, t1;
      Eigen::Vector3d colour(1, 1, 1);
      double hit_t = std::numeric_limits<double>::infinity();
      if (clip(ro, d, box, t0, t1)) {
        const Eigen::Vector3d a = ro + d * t0, b = ro + d * t1;
        Eigen::Vector3i last = voxel_key(a, res);
        traverse_voxels(a, b, res, true, [&](const Eigen::Vector3i& k) {
          if (map.voxel_state(k) == VoxelState::occupied) {
            // The face entered: the axis that changed from the previous voxel.
            Eigen::Vector3d normal = Eigen::Vector3d::Zero();
            const Eigen::Vector3i step = k - last;
            for (int i = 0; i < 3; ++i)
              if (step[i]) normal[i] = -step[i];
            if (normal.isZero()) normal = -d;
            const double shade = 0.45 + 0.55 * std::max(0.0, normal.normalized().dot(light));
            colour = height_colour((voxel_center(k, res).z() - zlo) / std::max(0.5, zhi - zlo)) * shade;
            hit_t = t0 + (voxel_center(k, res) - a).dot(d);
            return false;
          }
          last = k;
          return true;
        });
      }
      // Action nodes: spheres, occluding and occluded by the voxels.
      for (int i = 0; i < static_cast<int>(nodes.size()); ++i) {
        const double r = i == chosen ? 1.8 * o.node_radius : o.node_radius;
        const Eigen::Vector3d oc = ro - nodes[i].viewpoint.position;
        const double bq = oc.dot(d), cq = oc.squaredNorm() - r * r, disc = bq * bq - cq;
        if (disc < 0) continue;
        const double t = -bq - std::sqrt(disc);
        if (t <= 0 || t >= hit_t) continue;
        hit_t = t;
        const Eigen::Vector3d n = (ro + d * t - nodes[i].viewpoint.position).normalized();
        const double shade = 0.35 + 0.65 * std::max(0.0, n.dot(light));
        colour = (i == chosen ? Eigen::Vector3d(1.0, 0.15, 0.6) : Eigen::Vector3d(0.95, 0.1, 0.1)) * shade;
      }
      std::uint8_t* px = img.at(u, v);
      for (int c = 0; c < 3; ++c) px[c] = static_cast<std::uint8_t>(std::clamp(colour[c] * 255.0, 0.0, 255.0));
    }
  // Overlays: path, viewing direction of the chosen node, the drone.
  cv::Mat m(o.height, o.width, CV_8UC3, img.data.data());
  auto project = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p - centre;
    return cv::Point2d(q.dot(right) / scale + 0.5 * o.width, 0.5 * o.height - q.dot(up) / scale);
  };
  if (memory) draw_memory(m, *memory, project);
  std::vector<cv::Point> line;
  for (const auto& p : path) line.emplace_back(project(p));
  if (line.size() >= 2) cv::polylines(m, line, false, cv::Scalar(20, 20, 20), 2, cv::LINE_AA);
  if (tour && !tour->empty()) {
    // The policy's plan: legs from the drone through the ordered viewpoints, numbered.
    std::vector<cv::Point> legs{project(pose.position)};
    for (const auto& v : *tour) legs.emplace_back(project(v.position));
    const cv::Scalar orange(255, 140, 0);
    cv::polylines(m, legs, false, orange, 2, cv::LINE_AA);
    for (size_t k = 0; k < tour->size(); ++k) {
      cv::circle(m, legs[k + 1], 4, orange, cv::FILLED, cv::LINE_AA);
      cv::putText(m, std::to_string(k + 1), legs[k + 1] + cv::Point(5, -5), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                  cv::Scalar(160, 80, 0), 1, cv::LINE_AA);
    }
  }
  if (chosen >= 0 && chosen < static_cast<int>(nodes.size())) {
    const Viewpoint& vp = nodes[chosen].viewpoint;
    const Eigen::Vector3d tip = vp.position + 0.6 * Eigen::Vector3d(std::cos(vp.yaw), std::sin(vp.yaw), 0.0);
    cv::arrowedLine(m, project(vp.position), project(tip), cv::Scalar(200, 0, 120), 2, cv::LINE_AA, 0, 0.3);
  }
  const double yaw = pose.yaw();
  cv::circle(m, project(pose.position), 7, cv::Scalar(30, 170, 40), cv::FILLED, cv::LINE_AA);
  cv::arrowedLine(m, project(pose.position),
                  project(pose.position + 0.6 * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0)),
                  cv::Scalar(30, 170, 40), 2, cv::LINE_AA, 0, 0.3);
  return img;
}

}  // namespace qnav

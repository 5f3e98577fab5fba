#include "qnav/exploration/plugin_params.hpp"

#include <cmath>

#include "qnav/error.hpp"

namespace qnav::exploration {

ParamList band_params() {
  return {
      param<double>("floor_z", 0.0, "floor height of the scene, m"),
      param<double>("min_height", 0.4, "lowest viewpoint above the floor, m").range(0.0, 10),
      param<double>("max_height", 2.2, "highest viewpoint above the floor, m").range(0.1, 10),
  };
}

ParamList clustering_params() {
  return {
      param<int>("min_cluster_size", 20, "smallest frontier cluster kept, voxels").range(1, 1000000),
      param<double>("cluster_tolerance", 0.18, "Euclidean clustering tolerance, m (> sqrt(3) voxels: 26-connected)")
          .range(0.01, 5),
      param<double>("max_cluster_extent", 2.0, "clusters are split by PCA while a cell is farther than this from the mean, m")
          .range(0.1, 100),
      param<double>("cluster_sample", 0.3, "down-sampling of each cluster's cells for coverage, m").range(0.01, 5),
      param<double>("frontier_margin", 1.0, "frontiers count this far below and above the flying band, m").range(0.0, 10),
  };
}

ParamList path_params() {
  return {
      param<double>("safety_margin", 0.05,
                    "added to agent.body_radius for the safe A* and viewpoint clearance, m, from voxel boxes")
          .range(0.0, 2),
      param<std::string>("unknown_space", "blocked", "unknown space in the safe A*: blocked, or costly (unknown_cost per m)")
          .one_of({"blocked", "costly"}),
      param<double>("unknown_cost", 4.0, "cost factor of a step whose body sphere touches unknown space").range(1.0, 1000),
      param<double>("path_cell", 0.2,
                    "lattice of the safe A* and of viewpoint positions, m (a multiple of the map resolution)")
          .range(0.01, 2),
      param<double>("max_path_length", 40.0, "the safe A* field stops growing here, m").range(0.5, 1000),
      param<std::vector<double>>("path_extent", std::vector<double>{30.0, 30.0},
                                 "x, y size of the cached safe A* lattice centred on the first pose, m")
          .at_least(1.0),
  };
}

ClusteringOptions clustering_options(const Params& p) {
  ClusteringOptions o;
  o.min_size = p.get_int("min_cluster_size");
  o.tolerance = p.get_double("cluster_tolerance");
  o.max_extent = p.get_double("max_cluster_extent");
  o.sample_cell = p.get_double("cluster_sample");
  return o;
}

CylinderSampling cylinder_options(const Params& p, const Settings& s) {
  CylinderSampling c;
  c.r_min = p.get_double("radius_min");
  c.r_max = p.get_double("radius_max");
  if (c.r_min > c.r_max)
    throw ConfigError(p.key_path() + ".radius_min: " + std::to_string(c.r_min) + " is above radius_max " +
                      std::to_string(c.r_max));
  c.spacing = s.viewpoints.spacing;
  c.height_span = p.get_double("height_span");
  return c;
}

SafePathOptions path_options(const Params& p, const PluginContext& ctx) {
  SafePathOptions o;
  const double floor = p.get_double("floor_z");
  o.min_z = floor + p.get_double("min_height");
  o.max_z = floor + p.get_double("max_height");
  if (o.min_z >= o.max_z)
    throw ConfigError(p.key_path() + ".min_height: " + std::to_string(p.get_double("min_height")) +
                      " is not below max_height " + std::to_string(p.get_double("max_height")));
  o.radius = ctx.settings->agent.body_radius + p.get_double("safety_margin");
  o.free_start_radius = ctx.settings->agent.body_radius + p.get_double("safety_margin");
  o.unknown_blocked = p.get<std::string>("unknown_space") == "blocked";
  o.unknown_cost = p.get_double("unknown_cost");
  o.cell = p.get_double("path_cell");
  o.max_distance = p.get_double("max_path_length");
  const auto& e = p.get<std::vector<double>>("path_extent");
  if (e.size() != 2) throw ConfigError(p.key_path() + ".path_extent: expected two sizes [x, y]");
  o.extent = Eigen::Vector2d(e[0], e[1]);
  return o;
}

Frustum camera_frustum(const Settings& s) {
  Frustum f;
  f.hfov = s.camera.hfov_deg * M_PI / 180.0;
  f.vfov = s.camera.vfov_deg * M_PI / 180.0;
  f.range = s.map.max_range;
  return f;
}

ViewpointWeights viewpoint_weights(const Settings& s) {
  ViewpointWeights w;
  w.lambda_ig = s.viewpoints.lambda_ig;
  w.lambda_cov = s.viewpoints.lambda_cov;
  w.lambda_yaw = s.viewpoints.lambda_yaw;
  w.lambda_path = s.viewpoints.lambda_path;
  w.discounted = s.viewpoints.discounted;
  w.lambda_discount = s.viewpoints.lambda_discount;
  return w;
}

}  // namespace qnav::exploration

// node_generator "frontier_viewpoints": exploration action nodes (paper, Eq. 3). Frontier
// clusters (PCL Euclidean clustering, PCA split) with cylindrical viewpoint candidates around
// each, scored S = λ_IG·IG + λ_yaw·|Δψ| − λ_path·D and chosen greedily until each cluster is
// covered. The work is in libqnav_exploration (qnav/exploration/frontier_viewpoints.hpp).
#include <cmath>

#include "qnav/exploration/frontier_viewpoints.hpp"
#include "qnav/exploration/plugin_params.hpp"
#include "qnav/memory/memory_graph.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/node_generator.hpp"

namespace {

using namespace qnav::exploration;

class FrontierViewpointsPlugin final : public qnav::NodeGenerator {
 public:
  static qnav::ParamList parameters() {
    using qnav::param;
    return band_params() + clustering_params() + path_params() +
           qnav::ParamList{
               param<double>("radius_min", 1.0, "innermost ring of candidate viewpoints around a cluster, m").range(0.0, 20),
               param<double>("radius_max", 2.0, "outermost ring, m").range(0.0, 20),
               param<double>("height_span", 0.5, "candidate heights from the cluster's z - span to z + span, m")
                   .range(0.0, 5),
               param<int>("max_positions", 8,
                          "per cluster, only the positions that see most of its cells are scored (IG is the costly part)")
                   .range(1, 10000),
               param<double>("ray_step_deg", 10.0, "spacing of the rays that count visible unknown voxels (IG)")
                   .range(0.5, 45),
               param<double>("coverage_fraction", 0.8,
                             "greedy selection stops once this fraction of a cluster's cells is covered")
                   .range(0.0, 1.0),
               param<int>("max_per_cluster", 3, "most viewpoints selected per cluster").range(1, 100),
               param<int>("min_gain", 10, "viewpoints that would see fewer unknown voxels are dropped").range(0, 1000000),
               param<std::string>("gain_scale", "frontier_cells",
                                  "IG in Eq. 3: voxels (unknown voxels seen), frustum (that over a fully unknown "
                                  "frustum's count, 0-1) or frontier_cells (the cluster's down-sampled frontier cells in view, FUEL)")
                   .one_of({"voxels", "frustum", "frontier_cells"}),
               param<int>("refresh_top", 3, "the best this many nodes get a fresh IG (cached ones go stale)").range(0, 1000),
               param<bool>("turn_in_place", true, "also offer the current position with its best other yaw"),
               param<double>("looked_radius", 0.1,
                             "a viewpoint already reached (a decision pose this close, and within looked_yaw_deg) "
                             "is not offered again, m; 0: offer it whenever its IG counts")
                   .range(0.0, 10),
               param<double>("looked_yaw_deg", 7.5, "yaw tolerance of looked_radius, degrees").range(0.0, 180),
               param<int>("max_views", 0,
                          "a cluster looked at from this many decision poses (within radius_max + 0.5 m, its centroid "
                          "in view) that is still a frontier is given up, whatever its id; 0: never")
                   .range(0, 1000),
               param<bool>("connect_observation_nodes", true,
                           "connect each node to its nearest observation node (safe A* edge weight)"),
           };
  }

  FrontierViewpointsPlugin(const qnav::Params& p, const qnav::PluginContext& ctx) : gen_(options(p, ctx)) {}

  void reset() override { gen_.reset(); }

  std::vector<qnav::ActionNode> generate(const qnav::NodeGenerationInput& in) override {
    if (!in.map || !in.observation) return {};
    if (in.memory) gen_.observation_nodes().use_memory(*in.memory);
    return gen_.generate(*in.map, in.observation->pose);
  }

 private:
  static FrontierViewpointOptions options(const qnav::Params& p, const qnav::PluginContext& ctx) {
    const qnav::Settings& s = *ctx.settings;
    FrontierViewpointOptions o;
    o.clustering = clustering_options(p);
    o.frontier_margin = p.get_double("frontier_margin");
    o.path = path_options(p, ctx);
    o.sampling = cylinder_options(p, s);
    o.yaw_step = s.viewpoints.yaw_step_deg * M_PI / 180.0;
    o.frustum = camera_frustum(s);
    o.ray_step = p.get_double("ray_step_deg") * M_PI / 180.0;
    o.max_positions = p.get_int("max_positions");
    o.coverage_fraction = p.get_double("coverage_fraction");
    o.max_per_cluster = p.get_int("max_per_cluster");
    o.min_gain = p.get_int("min_gain");
    o.refresh_top = p.get_int("refresh_top");
    const std::string scale = p.get<std::string>("gain_scale");
    o.gain_scale = scale == "frustum" ? GainScale::frustum
                   : scale == "frontier_cells" ? GainScale::frontier_cells
                                               : GainScale::voxels;
    o.turn_in_place = p.get<bool>("turn_in_place");
    o.looked_radius = p.get_double("looked_radius");
    o.looked_yaw = p.get_double("looked_yaw_deg") * M_PI / 180.0;
    o.max_views = p.get_int("max_views");
    o.connect_observation_nodes = p.get<bool>("connect_observation_nodes");
    o.weights = viewpoint_weights(s);
    return o;
  }
  FrontierViewpoints gen_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::NodeGenerator, FrontierViewpointsPlugin, "frontier_viewpoints",
                     "viewpoints around frontier clusters scored by Eq. 3 (IG, yaw change, safe A* length)")

// node_generator "frontier_centroids": one action node per frontier cluster at its centroid
// (paper's "w/o viewpoint generation" ablation; the Topo-metric baseline). Same frontiers and
// safe A* as frontier_viewpoints, no viewpoint sampling.
#include <cmath>

#include "qnav/exploration/frontier_centroids.hpp"
#include "qnav/exploration/plugin_params.hpp"
#include "qnav/memory/memory_graph.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/node_generator.hpp"

namespace {

using namespace qnav::exploration;

class FrontierCentroidsPlugin final : public qnav::NodeGenerator {
 public:
  static qnav::ParamList parameters() {
    using qnav::param;
    return band_params() + clustering_params() + path_params() +
           qnav::ParamList{
               param<double>("search_radius", 1.0, "a centroid moves at most this far to where the body fits, m")
                   .range(0.0, 10),
               param<double>("min_distance", 0.5, "centroids nearer than this to the drone give no node, m").range(0.0, 10),
               param<double>("ray_step_deg", 8.0, "spacing of the rays that count visible unknown voxels (IG)")
                   .range(0.5, 45),
               param<int>("spins", 4, "when no cluster gives a node, turn 90 degrees in place up to this many times")
                   .range(0, 100),
               param<bool>("connect_observation_nodes", true,
                           "connect each node to its nearest observation node (safe A* edge weight)"),
           };
  }

  FrontierCentroidsPlugin(const qnav::Params& p, const qnav::PluginContext& ctx) : gen_(options(p, ctx)) {}
  void reset() override { gen_.reset(); }
  std::vector<qnav::ActionNode> generate(const qnav::NodeGenerationInput& in) override {
    if (!in.map || !in.observation) return {};
    if (in.memory) gen_.observation_nodes().use_memory(*in.memory);
    return gen_.generate(*in.map, in.observation->pose);
  }

 private:
  static FrontierCentroidOptions options(const qnav::Params& p, const qnav::PluginContext& ctx) {
    FrontierCentroidOptions o;
    o.clustering = clustering_options(p);
    o.frontier_margin = p.get_double("frontier_margin");
    o.path = path_options(p, ctx);
    o.search_radius = p.get_double("search_radius");
    o.min_distance = p.get_double("min_distance");
    o.frustum = camera_frustum(*ctx.settings);
    o.ray_step = p.get_double("ray_step_deg") * M_PI / 180.0;
    o.connect_observation_nodes = p.get<bool>("connect_observation_nodes");
    o.spins = p.get_int("spins");
    o.weights = viewpoint_weights(*ctx.settings);
    return o;
  }
  FrontierCentroids gen_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::NodeGenerator, FrontierCentroidsPlugin, "frontier_centroids",
                     "one node per frontier cluster at its centroid (the w/o viewpoint generation ablation)")

// node_generator "object_viewpoints": inspection viewpoints around suspected goal objects
// (the geometry of the paper's shortcut nodes, Eq. 4): cylindrical samples around each box in
// NodeGenerationInput::objects outside its safety margin, looking at it, scored
// S = λ_cov·Cov + λ_yaw·|Δψ| − λ_path·D. The trigger (feature matching) and the object
// retrieval that fill `objects` belong to the perception stages; with no objects it gives no node.
#include "qnav/exploration/object_viewpoints.hpp"
#include "qnav/exploration/plugin_params.hpp"
#include "qnav/memory/memory_graph.hpp"
#include "qnav/plugin/register.hpp"

namespace {

using namespace qnav::exploration;

class ObjectViewpointsPlugin final : public qnav::NodeGenerator {
 public:
  static qnav::ParamList parameters() {
    using qnav::param;
    return band_params() + path_params() +
           qnav::ParamList{
               param<std::string>("rings", "footprint",
                                  "inspection rings at a fixed distance from the box's footprint (footprint), or "
                                  "circles about its centre beyond its horizontal half-diagonal (centre, the earlier "
                                  "sampling; it used radius_max 1.6)")
                   .one_of({"footprint", "centre"}),
               param<double>("radius_min", 0.6, "innermost ring, m from the box's footprint (centre: beyond its half-diagonal)")
                   .range(0.0, 20),
               param<double>("radius_max", 1.1,
                             "outermost ring, m (within the goal_object stop's reach, task.success_distance - 0.2)")
                   .range(0.0, 20),
               param<double>("height_span", 0.5, "candidate heights from the box centre's z - span to z + span, m")
                   .range(0.0, 5),
               param<double>("object_margin", 0.5, "viewpoints stay at least this far from the box, m").range(0.0, 5),
               param<double>("surface_spacing", 0.1, "sampling of the box surface for Cov, m").range(0.01, 1),
               param<bool>("unknown_occludes", false, "unknown voxels hide the box (pessimistic Cov)"),
               param<double>("min_coverage", 0.05, "viewpoints seeing less of the box are dropped").range(0.0, 1),
               param<int>("max_nodes", 3, "nodes per object").range(1, 100),
               param<bool>("connect_observation_nodes", true,
                           "connect each node to its nearest observation node (safe A* edge weight)"),
           };
  }

  ObjectViewpointsPlugin(const qnav::Params& p, const qnav::PluginContext& ctx) : gen_(options(p, ctx)) {}
  void reset() override { gen_.reset(); }
  std::vector<qnav::ActionNode> generate(const qnav::NodeGenerationInput& in) override {
    if (!in.map || !in.observation || !in.objects) return {};
    if (in.memory) gen_.observation_nodes().use_memory(*in.memory);
    return gen_.generate(*in.map, in.observation->pose, *in.objects);
  }

 private:
  static ObjectViewpointOptions options(const qnav::Params& p, const qnav::PluginContext& ctx) {
    const qnav::Settings& s = *ctx.settings;
    ObjectViewpointOptions o;
    o.path = path_options(p, ctx);
    o.sampling = cylinder_options(p, s);
    o.footprint_rings = p.get<std::string>("rings") == "footprint";
    o.safety_margin = p.get_double("object_margin");
    o.surface_spacing = p.get_double("surface_spacing");
    o.unknown_occludes = p.get<bool>("unknown_occludes");
    o.min_coverage = p.get_double("min_coverage");
    o.max_nodes = p.get_int("max_nodes");
    o.connect_observation_nodes = p.get<bool>("connect_observation_nodes");
    o.frustum = camera_frustum(s);
    o.weights = viewpoint_weights(s);
    return o;
  }
  ObjectViewpoints gen_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::NodeGenerator, ObjectViewpointsPlugin, "object_viewpoints",
                     "inspection viewpoints around suspected goal objects scored by Eq. 4 (Cov, yaw change, safe A*)")

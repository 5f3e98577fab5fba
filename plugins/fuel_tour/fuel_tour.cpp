// selection_policy "fuel_tour": FUEL's hierarchical exploration planning over the exploration
// action nodes — a global tour through one viewpoint per frontier cluster (open asymmetric TSP
// on flight times), a local refinement over the viewpoints of the next clusters, and the first
// viewpoint of the refined tour as the decision (qnav/exploration/exploration_tour.hpp).
// Shortcut (object-inspection) nodes keep their priority, as greedy_score gives them; nodes
// outside any cluster (the turn in place) are taken only when no cluster is left, or, with
// tour_turn_in_place, are a stop of the tour priced by their turn; min_gain_ratio tours only
// the clusters that see at least that share of the best cluster's IG; objective: latency orders
// the tour by the clusters' IG-weighted arrival times instead of its length (docs/exploration.md).
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "qnav/exploration/exploration_tour.hpp"
#include "qnav/exploration/plugin_params.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/selection_policy.hpp"

namespace {

using namespace qnav::exploration;

// The tour's lengths treat unknown space as FUEL's tour does (as free by default): a frontier
// viewpoint's neighbourhood is mostly unknown, and blocking it would make most legs unflyable.
qnav::ParamList tour_path_params() {
  qnav::ParamList list = band_params() + path_params();
  for (qnav::ParamSpec& s : list) {
    if (s.name == "unknown_space") {
      s.default_value = std::string("costly");
      s.doc = "unknown space in the lengths between viewpoints: blocked, or costly (unknown_cost per m; 1 = free, FUEL)";
    } else if (s.name == "unknown_cost") {
      s.default_value = 1.0;
    }
  }
  return list;
}

class FuelTour final : public qnav::SelectionPolicy {
 public:
  static qnav::ParamList parameters() {
    using qnav::param;
    return tour_path_params() +
           qnav::ParamList{
               param<double>("w_dir", 1.5, "motion consistency: seconds added per radian between the velocity and the first leg")
                   .range(0.0, 100),
               param<int>("refine_clusters", 3, "clusters of the global tour whose viewpoints are refined locally")
                   .range(1, 20),
               param<double>("refine_radius", 5.0, "only clusters whose tour viewpoint is this close are refined (the first always), m")
                   .range(0.0, 1000),
               param<double>("min_candidate_distance", 0.75,
                             "viewpoints nearer the drone are used only when their cluster has no other, m")
                   .range(0.0, 100),
               param<double>("min_gain_ratio", 0.0,
                             "clusters whose best viewpoint's IG is below this share of the best cluster's stay out of "
                             "the tour while others remain (0: all toured, as FUEL does; docs/exploration.md)")
                   .range(0.0, 1.0),
               param<std::string>("objective", "time",
                                  "what the global tour minimises: time (its length in seconds, FUEL) or latency (the "
                                  "clusters' IG-weighted arrival times: see most soonest; docs/exploration.md)")
                   .one_of({"time", "latency"}),
               param<int>("exact_max", 12, "the tour is solved exactly (Held-Karp) up to this many clusters").range(1, 16),
               param<int>("restarts", 8, "local-search restarts of the tour beyond exact_max").range(0, 1000),
               param<int>("max_expansions", 20000, "bounded A* between two viewpoints, cells").range(100, 10000000),
               param<bool>("tour_turn_in_place", false,
                           "the turn in place (a node outside any cluster) is a stop of the tour, priced by its turn; "
                           "false: taken only when no cluster is left"),
               param<bool>("commit", true, "keep flying to the last chosen viewpoint while it is offered and not reached"),
               param<bool>("prefer_shortcut", true, "a shortcut node beats any exploration node"),
           };
  }

  FuelTour(const qnav::Params& p, const qnav::PluginContext& ctx)
      : prefer_shortcut_(p.get<bool>("prefer_shortcut")), tour_(options(p, ctx)) {}

  void reset() override {
    tour_.reset();
    planned_.clear();
    last_step_ = -1;
  }

  int select(const qnav::SelectionInput& in) override {
    planned_.clear();
    const std::vector<qnav::ActionNode>& nodes = *in.nodes;
    if (prefer_shortcut_) {
      const int s = best_by_score(nodes, [](const qnav::ActionNode& n) { return n.kind == qnav::ActionNode::Kind::shortcut; });
      if (s >= 0) {
        if (debug_) std::fprintf(stderr, "fuel_tour step %d: shortcut node %d (score %.1f)\n", in.step, s, nodes[s].viewpoint.score);
        planned_.push_back(nodes[s].viewpoint);
        return s;
      }
    }
    // Asked again in the same decision: the planner found no trajectory to the tour's choice
    // (the tour measures through unknown space, the planner may not). The best-scoring of the
    // nodes left (the turn in place among them) rather than the tour's next guess, so a start
    // boxed in by unknown space looks around instead of failing decision after decision.
    const bool reselection = in.step == last_step_;
    last_step_ = in.step;
    if (reselection) {
      const int b = best_by_score(nodes, [](const qnav::ActionNode&) { return true; });
      if (debug_) std::fprintf(stderr, "fuel_tour step %d: asked again, the best score of %zu nodes: %d\n", in.step, nodes.size(), b);
      if (b >= 0) planned_.push_back(nodes[b].viewpoint);
      return b;
    }
    if (in.map) {
      const TourPlan plan = tour_.plan(*in.map, in.pose, in.velocity, nodes);
      if (debug_)
        std::fprintf(stderr, "fuel_tour step %d at (%.2f %.2f %.2f) v %.2f: %d clusters, %d exhausted, %s %d (cluster %d, D %.2f, IG %.0f), tour %.1f s\n",
                     in.step, in.pose.position.x(), in.pose.position.y(), in.pose.position.z(), in.velocity.norm(),
                     plan.clusters, plan.exhausted, plan.committed ? "kept" : "chosen", plan.chosen, plan.chosen >= 0 ? nodes[plan.chosen].cluster : -1,
                     plan.chosen >= 0 ? nodes[plan.chosen].path_length : -1.0,
                     plan.chosen >= 0 ? nodes[plan.chosen].information : -1.0, plan.cost);
      if (plan.chosen >= 0) {
        for (int i : plan.tour) planned_.push_back(nodes[i].viewpoint);
        return plan.chosen;
      }
    }
    // No cluster left to tour (or no map): the best-scoring of the rest.
    const int b = best_by_score(nodes, [](const qnav::ActionNode&) { return true; });
    if (b >= 0) planned_.push_back(nodes[b].viewpoint);
    return b;
  }

  std::vector<qnav::Viewpoint> planned_tour() const override { return planned_; }

 private:
  template <class Pred>
  static int best_by_score(const std::vector<qnav::ActionNode>& nodes, Pred keep) {
    int best = -1;
    for (int i = 0; i < static_cast<int>(nodes.size()); ++i)
      if (keep(nodes[i]) && (best < 0 || nodes[i].viewpoint.score > nodes[best].viewpoint.score)) best = i;
    return best;
  }

  static ExplorationTourOptions options(const qnav::Params& p, const qnav::PluginContext& ctx) {
    const qnav::Settings& s = *ctx.settings;
    ExplorationTourOptions o;
    o.path = path_options(p, ctx);
    o.cost.v_max = s.agent.v_max;
    o.cost.yaw_rate_max = s.agent.yaw_rate_max_deg * M_PI / 180.0;
    o.cost.w_dir = p.get_double("w_dir");
    o.refine_clusters = p.get_int("refine_clusters");
    o.refine_radius = p.get_double("refine_radius");
    o.min_candidate_distance = p.get_double("min_candidate_distance");
    o.min_gain_ratio = p.get_double("min_gain_ratio");
    o.commit = p.get<bool>("commit");
    o.tour_turn_in_place = p.get<bool>("tour_turn_in_place");
    o.objective = p.get<std::string>("objective") == "latency" ? TourObjective::latency : TourObjective::time;
    o.atsp.exact_max = p.get_int("exact_max");
    o.atsp.restarts = p.get_int("restarts");
    o.max_expansions = static_cast<size_t>(p.get_int("max_expansions"));
    return o;
  }

  bool prefer_shortcut_;
  bool debug_ = std::getenv("QNAV_DEBUG_TOUR") != nullptr;  // one line per decision on stderr
  ExplorationTour tour_;
  std::vector<qnav::Viewpoint> planned_;
  int last_step_ = -1;  // the decision of the last select()
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::SelectionPolicy, FuelTour, "fuel_tour",
                     "FUEL's global tour (open ATSP over frontier clusters) with local viewpoint refinement")

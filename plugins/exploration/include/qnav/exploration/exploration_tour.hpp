#pragma once
// FUEL's hierarchical exploration planning ("FUEL: Fast UAV Exploration using Incremental
// Frontier Structure and Hierarchical Planning", Zhou et al., RA-L 2021) as a way of choosing
// among the exploration action nodes of Eq. 3:
//
// 1. Cost of flying from viewpoint a to viewpoint b: the time it takes, the larger of the
//    translation time and the turning time,
//        t(a, b) = max(L(a, b) / v_max, |ψ_b − ψ_a| / ψ̇_max),
//    with L the safe-lattice path length; the first leg, from the drone, adds FUEL's motion
//    consistency term w_dir·∠(v, b − a) to the translation time, so a tour that keeps flying
//    the way the drone already moves is preferred.
// 2. Global tour: one viewpoint per frontier cluster (the one seeing most, at least
//    min_candidate_distance away when there is one), ordered by an open asymmetric TSP from the
//    drone (qnav/exploration/atsp.hpp).
// 3. Local refinement: for the first few clusters of the tour, every viewpoint the generator
//    offers for them; the cheapest sequence through one viewpoint per cluster (a shortest path
//    through the layered graph, ending at the next cluster's tour viewpoint) gives the next
//    viewpoint.
//
// Path lengths between viewpoints are computed on the same lattice as D_i (the safe A*) but,
// as FUEL does for its tour, with unknown space as cheap as `unknown_cost` says (default: free);
// straight segments through passable cells are taken as they are; the other pairs come from
// Dijkstra fields on the lattice, one per viewpoint with missing partners (a new cluster costs
// one field). A length is cached per pair of lattice cells while both viewpoints stay on offer.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <utility>
#include <vector>

#include "qnav/exploration/atsp.hpp"
#include "qnav/exploration/safe_path_field.hpp"
#include "qnav/types/action_node.hpp"
#include "qnav/types/pose.hpp"

namespace qnav::exploration {

struct TourCostOptions {
  double v_max = 2.0;               // m/s (agent.v_max)
  double yaw_rate_max = M_PI / 2;   // rad/s (agent.yaw_rate_max_deg)
  double w_dir = 1.5;               // s per rad of angle between the velocity and the first leg (FUEL)
  double min_speed = 0.1;           // below this the drone has no direction of motion, m/s
};

// t(a, b) of the header comment, seconds.
double leg_time(double path_length, double yaw_from, double yaw_to, const TourCostOptions& o);
// The first leg from the drone at `here` with `velocity`: the motion-consistency term added.
double first_leg_time(double path_length, const Eigen::Vector3d& here, double yaw_now, const Eigen::Vector3d& velocity,
                      const Viewpoint& to, const TourCostOptions& o);

// A layered graph: layer 0 is reached from the start, every node of layer k connects to every
// node of layer k+1. Returns the index chosen in each layer on the cheapest path and its cost
// (empty when some layer is empty).
struct LayeredPath {
  std::vector<int> chosen;
  double cost = 0.0;
};
// start_cost[j]: start -> node j of layer 0; edge_cost(k, i, j): node i of layer k -> node j of
// layer k+1; sizes[k] nodes in layer k.
LayeredPath cheapest_layered_path(const std::vector<int>& sizes, const std::function<double(int j)>& start_cost,
                                  const std::function<double(int layer, int from, int to)>& edge_cost);

// What the global tour minimises. time: its length in seconds (FUEL: the exploration ends
// soonest). latency: the clusters' IG-weighted arrival times (atsp.hpp: open_tour_latency),
// so a near cluster that sees much goes before a nearer one that sees little; the area under
// the explored-volume curve is what this objective maximises.
enum class TourObjective { time, latency };

// The defaults are FUEL's rules, as the fuel_tour plugin's; configs/exploration/tour.yaml turns
// on the turn in place and a gain ratio of 0.7 (docs/exploration.md).
struct ExplorationTourOptions {
  SafePathOptions path;             // the lattice (and its unknown-space cost) for lengths between viewpoints
  TourCostOptions cost;
  AtspOptions atsp;
  TourObjective objective = TourObjective::time;
  int refine_clusters = 3;          // clusters of the tour whose viewpoints are refined locally
  double refine_radius = 5.0;       // ... only those whose tour viewpoint is this close, m (the first always)
  double min_candidate_distance = 0.75;  // viewpoints closer to the drone only when a cluster has no other, m
  double min_gain_ratio = 0.0;      // clusters whose best IG is below this share of the best cluster's wait
                                    // outside the tour (0: every cluster is toured, as FUEL does)
  size_t max_expansions = 20000;    // bounded A* between two viewpoints
  bool tour_turn_in_place = false;  // an exploration node outside any cluster (the turn in place) is a stop
                                    // of the tour (true) or taken only when no cluster is left (false)
  bool commit = true;               // keep flying to the last chosen viewpoint while it is on offer and not reached
  double reached_distance = 0.3;    // a chosen viewpoint is reached this close, m ...
  double reached_yaw = 0.35;        // ... and within this yaw, rad
};

// What one decision planned.
struct TourPlan {
  int chosen = -1;                  // index into the offered nodes (-1: no exploration node)
  std::vector<int> tour;            // node indices in visiting order (refined ones first)
  double cost = 0.0;                // seconds along `tour` from the drone
  int clusters = 0;                 // clusters in the global tour
  int exhausted = 0;                // clusters skipped: their viewpoint was reached and they did not change
  bool committed = false;           // the last decision's viewpoint was kept (ExplorationTourOptions::commit)
};

class ExplorationTour {
 public:
  explicit ExplorationTour(const ExplorationTourOptions& options);
  void reset();
  // Plans over the exploration nodes of `nodes` that belong to a cluster (ActionNode::cluster
  // >= 0). D_i (ActionNode::path_length) is the first leg's length where the generator gave one.
  TourPlan plan(const OccupancyMap& map, const Pose& pose, const Eigen::Vector3d& velocity,
                const std::vector<ActionNode>& nodes);

  // Path length between two viewpoints (cached); infinity when the bounded A* finds none.
  double length(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b);
  const ExplorationTourOptions& options() const { return options_; }
  size_t cached_lengths() const { return cache_.size(); }

 private:
  // Keys of nodes outside any cluster in the tour's grouping: kLooseNode - node index.
  static constexpr int kLooseNode = -2;
  bool straight_clear(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b);
  // Computes and caches the lengths between all pairs of `points` not cached yet.
  void prefetch_lengths(const OccupancyMap& map, const std::vector<Eigen::Vector3d>& points);
  std::pair<std::uint64_t, std::uint64_t> pair_key(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
  std::uint64_t cell_key(const Eigen::Vector3d& p) const;

  ExplorationTourOptions options_;
  SafePathField field_;
  struct Cached {
    double length;
    std::uint64_t used;  // the decision that last asked for it
  };
  std::map<std::pair<std::uint64_t, std::uint64_t>, Cached> cache_;  // key: the two cells, smaller first
  std::uint64_t decision_ = 0;
  // The cluster chosen last and its viewpoint: reached and unchanged means its frontier cannot
  // be seen from there, and it is not chosen again while the cluster keeps its id.
  int last_cluster_ = -1;
  Viewpoint last_viewpoint_;
  bool have_last_ = false;
  std::vector<int> exhausted_;
};

}  // namespace qnav::exploration

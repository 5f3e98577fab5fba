// FUEL's hierarchical exploration planning (qnav/exploration/atsp.hpp, exploration_tour.hpp):
// the open ATSP solver against brute force, the tour against greedy orders, the local
// refinement and the tour policy's rules on hand-built maps and nodes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "qnav/exploration/atsp.hpp"
#include "qnav/exploration/exploration_tour.hpp"
#include "test_grid.hpp"

using namespace qnav;
using namespace qnav::exploration;

namespace {

// Random asymmetric costs: distances between random points plus a direction-dependent term.
Eigen::MatrixXd random_costs(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 10.0), extra(0.0, 3.0);
  std::vector<Eigen::Vector2d> p(n);
  for (auto& q : p) q = {u(rng), u(rng)};
  Eigen::MatrixXd c(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) c(i, j) = i == j ? 0.0 : (p[i] - p[j]).norm() + extra(rng);
  return c;
}

// The least objective(order) over every open tour from node 0 through n nodes.
template <class Objective>
double brute_force_min(int n, Objective objective) {
  std::vector<int> rest(n - 1);
  std::iota(rest.begin(), rest.end(), 1);
  double best = std::numeric_limits<double>::infinity();
  do {
    std::vector<int> t{0};
    t.insert(t.end(), rest.begin(), rest.end());
    best = std::min(best, objective(t));
  } while (std::next_permutation(rest.begin(), rest.end()));
  return best;
}

double brute_force(const Eigen::MatrixXd& c) {
  return brute_force_min(static_cast<int>(c.rows()), [&](const std::vector<int>& t) { return open_tour_cost(c, t); });
}

// `ratio(trial)` is a local-search result over the optimum on one small instance: never below
// 1, within 2% on average over the trials and 10% at worst.
template <class Ratio>
void expect_near_optimal(int trials, Ratio ratio) {
  double worst = 0.0, sum = 0.0;
  for (int trial = 0; trial < trials; ++trial) {
    const double r = ratio(trial);
    EXPECT_GE(r, 1.0 - 1e-9) << "trial " << trial;
    worst = std::max(worst, r);
    sum += r;
  }
  EXPECT_LE(sum / trials, 1.02);
  EXPECT_LE(worst, 1.10);
}

bool is_permutation_from_start(const std::vector<int>& order, int n) {
  if (static_cast<int>(order.size()) != n || order.front() != 0) return false;
  std::vector<int> s = order;
  std::sort(s.begin(), s.end());
  for (int i = 0; i < n; ++i)
    if (s[i] != i) return false;
  return true;
}

}  // namespace

TEST(Atsp, HeldKarpMatchesBruteForce) {
  std::mt19937_64 rng(7);
  for (int n = 1; n <= 9; ++n)
    for (int trial = 0; trial < 4; ++trial) {
      const Eigen::MatrixXd c = random_costs(n, rng);
      const AtspTour t = solve_open_atsp(c);
      ASSERT_TRUE(t.exact);
      ASSERT_TRUE(is_permutation_from_start(t.order, n)) << "n=" << n;
      EXPECT_NEAR(t.cost, brute_force(c), 1e-9) << "n=" << n << " trial " << trial;
      EXPECT_NEAR(t.cost, open_tour_cost(c, t.order), 1e-9);
    }
}

TEST(Atsp, LocalSearchIsNearOptimalOnSmallInstances) {
  std::mt19937_64 rng(11);
  AtspOptions local;
  local.exact_max = 0;  // force the local search
  expect_near_optimal(20, [&](int) {
    const Eigen::MatrixXd c = random_costs(9, rng);
    const AtspTour t = solve_open_atsp(c, local);
    EXPECT_FALSE(t.exact);
    EXPECT_TRUE(is_permutation_from_start(t.order, 9));
    return t.cost / brute_force(c);
  });
}

TEST(Atsp, NeverWorseThanGreedyOrders) {
  // 30 clusters, as in an apartment: the tour against the nearest-next order and against
  // visiting in the order of a score (what a greedy policy does over successive decisions).
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::MatrixXd c = random_costs(31, rng);
    const AtspTour t = solve_open_atsp(c);
    ASSERT_TRUE(is_permutation_from_start(t.order, 31));
    std::vector<int> nearest{0};
    std::vector<char> used(31, 0);
    used[0] = 1;
    for (int k = 1; k < 31; ++k) {
      int b = -1;
      for (int j = 1; j < 31; ++j)
        if (!used[j] && (b < 0 || c(nearest.back(), j) < c(nearest.back(), b))) b = j;
      used[b] = 1;
      nearest.push_back(b);
    }
    std::vector<int> by_score(30);
    std::iota(by_score.begin(), by_score.end(), 1);
    std::shuffle(by_score.begin(), by_score.end(), rng);
    by_score.insert(by_score.begin(), 0);
    EXPECT_LE(t.cost, open_tour_cost(c, nearest) + 1e-9);
    EXPECT_LE(t.cost, open_tour_cost(c, by_score) + 1e-9);
  }
}

TEST(Atsp, AvoidsUnflyableLegsAndRejectsABadMatrix) {
  // 0 -> 1 -> 2 -> 3 is the only order without an infinite leg.
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd c = Eigen::MatrixXd::Constant(4, 4, inf);
  c(0, 1) = 5;
  c(1, 2) = 5;
  c(2, 3) = 5;
  for (AtspOptions o : {AtspOptions{}, AtspOptions{0, 4, 1}}) {
    const AtspTour t = solve_open_atsp(c, o);
    EXPECT_EQ(t.order, (std::vector<int>{0, 1, 2, 3}));
    EXPECT_DOUBLE_EQ(t.cost, 15.0);
  }
  EXPECT_THROW(solve_open_atsp(Eigen::MatrixXd::Zero(3, 4)), std::invalid_argument);
}

namespace {

double brute_force_latency(const Eigen::MatrixXd& c, const Eigen::VectorXd& w) {
  return brute_force_min(static_cast<int>(c.rows()),
                         [&](const std::vector<int>& t) { return open_tour_latency(c, w, t); });
}

Eigen::VectorXd random_weights(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 100.0);
  Eigen::VectorXd w(n);
  for (int i = 0; i < n; ++i) w[i] = u(rng);
  return w;
}

}  // namespace

TEST(AtspLatency, TheLatencyIsTheWeightedArrivalTime) {
  // 0 -> 1 (2 s) -> 2 (3 s): node 1 is reached at 2 s, node 2 at 5 s.
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(3, 3);
  c(0, 1) = 2;
  c(1, 2) = 3;
  c(0, 2) = 4;
  c(2, 1) = 1;
  const Eigen::Vector3d w(7.0, 10.0, 1.0);  // the start's weight is never used
  EXPECT_DOUBLE_EQ(open_tour_latency(c, w, {0, 1, 2}), 10 * 2.0 + 1 * 5.0);
  EXPECT_DOUBLE_EQ(open_tour_latency(c, w, {0, 2, 1}), 1 * 4.0 + 10 * 5.0);
  // Both orders take 5 s; reaching the heavy node first is the lower latency.
  EXPECT_EQ(solve_open_latency_tour(c, w).order, (std::vector<int>{0, 1, 2}));
}

TEST(AtspLatency, HeldKarpMatchesBruteForce) {
  std::mt19937_64 rng(5);
  for (int n = 1; n <= 8; ++n)
    for (int trial = 0; trial < 4; ++trial) {
      const Eigen::MatrixXd c = random_costs(n, rng);
      const Eigen::VectorXd w = random_weights(n, rng);
      const AtspTour t = solve_open_latency_tour(c, w);
      ASSERT_TRUE(t.exact);
      ASSERT_TRUE(is_permutation_from_start(t.order, n)) << "n=" << n;
      EXPECT_NEAR(t.cost, brute_force_latency(c, w), 1e-6) << "n=" << n << " trial " << trial;
      EXPECT_NEAR(t.cost, open_tour_latency(c, w, t.order), 1e-6);
    }
}

TEST(AtspLatency, LocalSearchIsNearOptimalOnSmallInstances) {
  std::mt19937_64 rng(13);
  AtspOptions local;
  local.exact_max = 0;  // force the local search
  expect_near_optimal(20, [&](int) {
    const Eigen::MatrixXd c = random_costs(9, rng);
    const Eigen::VectorXd w = random_weights(9, rng);
    const AtspTour t = solve_open_latency_tour(c, w, local);
    EXPECT_FALSE(t.exact);
    EXPECT_TRUE(is_permutation_from_start(t.order, 9));
    EXPECT_NEAR(t.cost, open_tour_latency(c, w, t.order), 1e-6);
    return t.cost / brute_force_latency(c, w);
  });
}

TEST(AtspLatency, NeverWorseThanTheShortestTourOrTheRatioOrder) {
  // 30 clusters: the latency tour against the length-optimal tour, scored by latency.
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::MatrixXd c = random_costs(31, rng);
    const Eigen::VectorXd w = random_weights(31, rng);
    const AtspTour t = solve_open_latency_tour(c, w);
    ASSERT_TRUE(is_permutation_from_start(t.order, 31));
    EXPECT_LE(t.cost, open_tour_latency(c, w, solve_open_atsp(c).order) + 1e-6);
    std::vector<int> by_weight(30);
    std::iota(by_weight.begin(), by_weight.end(), 1);
    std::sort(by_weight.begin(), by_weight.end(), [&](int a, int b) { return w[a] > w[b]; });
    by_weight.insert(by_weight.begin(), 0);
    EXPECT_LE(t.cost, open_tour_latency(c, w, by_weight) + 1e-6);
  }
}

TEST(AtspLatency, RejectsBadWeights) {
  const Eigen::MatrixXd c = Eigen::MatrixXd::Ones(3, 3);
  EXPECT_THROW(solve_open_latency_tour(c, Eigen::VectorXd::Ones(2)), std::invalid_argument);
  EXPECT_THROW(solve_open_latency_tour(c, Eigen::Vector3d(0, -1, 1)), std::invalid_argument);
  EXPECT_THROW(solve_open_latency_tour(c, Eigen::Vector3d(0, std::nan(""), 1)), std::invalid_argument);
  EXPECT_THROW(solve_open_latency_tour(Eigen::MatrixXd::Ones(2, 3), Eigen::Vector3d::Ones()), std::invalid_argument);
}

TEST(TourCosts, TimeIsTheLargerOfFlyingAndTurning) {
  TourCostOptions o;  // 2 m/s, 90°/s
  EXPECT_NEAR(leg_time(4.0, 0.0, 0.0, o), 2.0, 1e-12);
  EXPECT_NEAR(leg_time(1.0, 0.0, M_PI, o), 2.0, 1e-12);  // turning half round takes longer
  EXPECT_NEAR(leg_time(0.1, 3.0, -3.0, o), (2 * M_PI - 6.0) / (M_PI / 2), 1e-12);  // the short way round
  // Motion consistency: flying on costs nothing extra, turning back costs w_dir·π.
  const Viewpoint ahead{{3, 0, 1}, 0.0, 0.0}, behind{{-3, 0, 1}, 0.0, 0.0};
  const Eigen::Vector3d here(0, 0, 1), v(1.5, 0, 0);
  EXPECT_NEAR(first_leg_time(3.0, here, 0.0, v, ahead, o), 1.5, 1e-9);
  EXPECT_NEAR(first_leg_time(3.0, here, 0.0, v, behind, o), 1.5 + o.w_dir * M_PI, 1e-9);
  EXPECT_NEAR(first_leg_time(3.0, here, 0.0, Eigen::Vector3d::Zero(), behind, o), 1.5, 1e-9);
}

TEST(TourRefinement, PicksTheCheaperOfTwoOptions) {
  // Two layers of two viewpoints. Option A is the cheaper first leg (1 + 10), option B the
  // cheaper sequence (2 + 1): B wins; with the second layer's costs swapped, A wins.
  auto run = [](double a_then, double b_then) {
    return cheapest_layered_path(
        {2, 1}, [](int j) { return j == 0 ? 1.0 : 2.0; },
        [&](int, int i, int) { return i == 0 ? a_then : b_then; });
  };
  const LayeredPath b = run(10.0, 1.0);
  EXPECT_EQ(b.chosen, (std::vector<int>{1, 0}));
  EXPECT_DOUBLE_EQ(b.cost, 3.0);
  const LayeredPath a = run(1.0, 10.0);
  EXPECT_EQ(a.chosen, (std::vector<int>{0, 0}));
  EXPECT_DOUBLE_EQ(a.cost, 2.0);
  EXPECT_TRUE(cheapest_layered_path({2, 0}, [](int) { return 0.0; }, [](int, int, int) { return 0.0; }).chosen.empty());
}

namespace {

// A 12 x 4 m room, known free between 0.2 and 2.6 m, walls around it.
void free_room(test::TestGrid& g) {
  g.set({-0.5, -0.5, -0.1}, {12.5, 4.5, 3.0}, VoxelState::occupied);
  g.set({0.0, 0.0, 0.2}, {12.0, 4.0, 2.6}, VoxelState::free);
}

ExplorationTourOptions tour_options() {
  ExplorationTourOptions o;
  o.path.min_z = 0.4;
  o.path.max_z = 2.2;
  o.path.extent = {30, 30};
  o.cost.w_dir = 0.0;
  return o;
}

ActionNode node(int cluster, Eigen::Vector3d p, double yaw, double information, double d = -1.0) {
  ActionNode n;
  n.cluster = cluster;
  n.viewpoint.position = p;
  n.viewpoint.yaw = yaw;
  n.information = information;
  n.path_length = d;
  return n;
}

Pose pose_at(const Eigen::Vector3d& p, double yaw = 0.0) {
  Pose q;
  q.position = p;
  q.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return q;
}

}  // namespace

TEST(ExplorationTour, VisitsClustersAlongTheRoomNotBackAndForth) {
  test::TestGrid g;
  free_room(g);
  ExplorationTour tour(tour_options());
  // Clusters at x = 9, 3, 6 (ids out of order); the drone at x = 1: the tour goes 3, 6, 9.
  std::vector<ActionNode> nodes{node(1, {9.1, 2.1, 1.3}, 0.0, 50), node(2, {3.1, 2.1, 1.3}, 0.0, 50),
                                node(3, {6.1, 2.1, 1.3}, 0.0, 50)};
  const TourPlan plan = tour.plan(g, pose_at({1.1, 2.1, 1.3}), Eigen::Vector3d::Zero(), nodes);
  EXPECT_EQ(plan.clusters, 3);
  EXPECT_EQ(plan.chosen, 1);
  EXPECT_EQ(plan.tour, (std::vector<int>{1, 2, 0}));
  EXPECT_NEAR(plan.cost, 8.0 / 2.0, 1e-6);  // 8 m of straight flight at 2 m/s, no turning
}

TEST(ExplorationTour, TheLatencyObjectiveSeesMostFirst) {
  test::TestGrid g;
  free_room(g);
  // From x = 5: a cluster 1 m behind that sees little, and one 3 m ahead that sees much. The
  // shortest tour takes the near one first (1 + 4 m against 3 + 4 m); by latency the far one
  // goes first (sees 200 at 1.5 s and 10 at 3.5 s, against 10 at 0.5 s and 200 at 2.5 s).
  std::vector<ActionNode> nodes{node(1, {4.1, 2.1, 1.3}, 0.0, 10), node(2, {8.1, 2.1, 1.3}, 0.0, 200)};
  ExplorationTour by_time(tour_options());
  const TourPlan t = by_time.plan(g, pose_at({5.1, 2.1, 1.3}), Eigen::Vector3d::Zero(), nodes);
  EXPECT_EQ(t.chosen, 0);
  ExplorationTourOptions o = tour_options();
  o.objective = TourObjective::latency;
  ExplorationTour by_latency(o);
  const TourPlan l = by_latency.plan(g, pose_at({5.1, 2.1, 1.3}), Eigen::Vector3d::Zero(), nodes);
  EXPECT_EQ(l.chosen, 1);
  EXPECT_EQ(l.tour, (std::vector<int>{1, 0}));
  EXPECT_NEAR(l.cost, (3.0 + 4.0) / 2.0, 1e-6);  // still the tour's time in seconds
}

TEST(ExplorationTour, RefinementPicksTheViewpointOnTheWay) {
  test::TestGrid g;
  free_room(g);
  ExplorationTour tour(tour_options());
  // Cluster 1 offers a viewpoint slightly nearer the drone but behind it (x = 0.3) and one on
  // the way to cluster 2 (x = 2.5); the global tour stands for cluster 1 with the one that sees
  // most (the one behind), the refinement takes the one on the way.
  std::vector<ActionNode> nodes{node(1, {0.3, 2.1, 1.3}, 0.0, 80), node(1, {2.5, 2.1, 1.3}, 0.0, 60),
                                node(2, {8.1, 2.1, 1.3}, 0.0, 50)};
  const TourPlan plan = tour.plan(g, pose_at({1.3, 2.1, 1.3}), Eigen::Vector3d::Zero(), nodes);
  EXPECT_EQ(plan.chosen, 1);
  ASSERT_GE(plan.tour.size(), 2u);
  EXPECT_EQ(plan.tour[1], 2);
}

TEST(ExplorationTour, IgnoresShortcutAndClusterlessNodes) {
  test::TestGrid g;
  free_room(g);
  ExplorationTour tour(tour_options());
  std::vector<ActionNode> nodes{node(-1, {1.5, 2.1, 1.3}, 1.0, 500), node(4, {7.1, 2.1, 1.3}, 0.0, 20)};
  ActionNode shortcut = node(9, {1.9, 2.1, 1.3}, 0.0, 1.0);
  shortcut.kind = ActionNode::Kind::shortcut;
  nodes.push_back(shortcut);
  const TourPlan plan = tour.plan(g, pose_at({1.1, 2.1, 1.3}), Eigen::Vector3d::Zero(), nodes);
  EXPECT_EQ(plan.chosen, 1);
  EXPECT_EQ(plan.clusters, 1);
  ExplorationTour none(tour_options());
  EXPECT_EQ(none.plan(g, pose_at({1.1, 2.1, 1.3}), Eigen::Vector3d::Zero(), {nodes[0], nodes[2]}).chosen, -1);
}

TEST(ExplorationTour, TheTurnInPlaceIsAStopOfTheTourWhenAsked) {
  test::TestGrid g;
  free_room(g);
  // The turn in place (no cluster, at the drone, a quarter turn: 1 s at 90 deg/s) and two
  // clusters 3 m and 8 m down the room (1.5 s and 4 s of flight).
  const Eigen::Vector3d here(1.1, 2.1, 1.3);
  std::vector<ActionNode> nodes{node(2, {4.1, 2.1, 1.3}, 0.0, 50), node(-1, here, M_PI / 2, 40, 0.0),
                                node(3, {9.1, 2.1, 1.3}, 0.0, 50)};
  ExplorationTourOptions o = tour_options();
  ExplorationTour off(o);
  EXPECT_EQ(off.plan(g, pose_at(here), Eigen::Vector3d::Zero(), nodes).chosen, 0);  // only when no cluster is left
  o.tour_turn_in_place = true;
  ExplorationTour on(o);
  const TourPlan plan = on.plan(g, pose_at(here), Eigen::Vector3d::Zero(), nodes);
  EXPECT_EQ(plan.clusters, 3);
  EXPECT_EQ(plan.chosen, 1);  // turning first costs 1 s; turning back after 8 m would cost the flight back
  EXPECT_EQ(plan.tour, (std::vector<int>{1, 0, 2}));
  // min_gain_ratio prices it like a cluster: seeing less than 90% of the best, it waits.
  o.min_gain_ratio = 0.9;
  ExplorationTour choosy(o);
  EXPECT_EQ(choosy.plan(g, pose_at(here), Eigen::Vector3d::Zero(), nodes).chosen, 0);
}

TEST(ExplorationTour, AReachedViewpointOfAnUnchangedClusterIsNotChosenAgain) {
  test::TestGrid g;
  free_room(g);
  ExplorationTourOptions o = tour_options();
  ExplorationTour tour(o);
  std::vector<ActionNode> nodes{node(1, {2.1, 2.1, 1.3}, 0.0, 50), node(2, {9.1, 2.1, 1.3}, 0.0, 50)};
  EXPECT_EQ(tour.plan(g, pose_at({1.1, 2.1, 1.3}), Eigen::Vector3d::Zero(), nodes).chosen, 0);
  // The drone flew there; cluster 1 kept its id (its frontier was not seen from there).
  const TourPlan again = tour.plan(g, pose_at({2.1, 2.1, 1.3}), Eigen::Vector3d::Zero(), nodes);
  EXPECT_EQ(again.chosen, 1);
  EXPECT_EQ(again.exhausted, 1);
  // Once cluster 1 changes (a new id), it is toured again.
  nodes[0].cluster = 5;
  EXPECT_EQ(tour.plan(g, pose_at({9.1, 2.1, 1.3}), Eigen::Vector3d::Zero(), nodes).chosen, 0);
}

TEST(ExplorationTour, KeepsFlyingToTheLastViewpointUntilReached) {
  test::TestGrid g;
  free_room(g);
  ExplorationTourOptions o = tour_options();
  ExplorationTour tour(o);
  const std::vector<ActionNode> first{node(1, {4.1, 2.1, 1.3}, 0.0, 50), node(2, {0.5, 2.1, 1.3}, 0.0, 50)};
  const Eigen::Vector3d start(2.1, 2.1, 1.3);
  ASSERT_EQ(tour.plan(g, pose_at(start), Eigen::Vector3d::Zero(), first).chosen, 1);  // the near end first
  // Part way there, cluster 1 was seen and a new one appears 0.8 m behind the drone: from
  // here the open tour would turn round (0.8 + 1.8 m against 1.0 + 1.8 m).
  const std::vector<ActionNode> second{first[1], node(3, {2.3, 2.1, 1.3}, 0.0, 50)};
  const Pose mid = pose_at({1.5, 2.1, 1.3});
  const TourPlan kept = tour.plan(g, mid, Eigen::Vector3d::Zero(), second);
  EXPECT_TRUE(kept.committed);
  EXPECT_EQ(kept.chosen, 0);
  o.commit = false;
  ExplorationTour free_mind(o);
  free_mind.plan(g, pose_at(start), Eigen::Vector3d::Zero(), first);
  const TourPlan turned = free_mind.plan(g, mid, Eigen::Vector3d::Zero(), second);
  EXPECT_FALSE(turned.committed);
  EXPECT_EQ(turned.chosen, 1);
}

TEST(ExplorationTour, LengthsGoAroundWalls) {
  test::TestGrid g;
  free_room(g);
  g.set({5.9, 0.0, 0.0}, {6.1, 3.0, 3.0}, VoxelState::occupied);  // a wall with a 1 m gap at y > 3
  ExplorationTour tour(tour_options());
  const double straight = tour.length(g, {3.1, 2.1, 1.3}, {4.1, 2.1, 1.3});
  EXPECT_NEAR(straight, 1.0, 1e-9);
  const double around = tour.length(g, {3.1, 1.1, 1.3}, {9.1, 1.1, 1.3});
  // Via the gap: the body (0.3 m) passes at y >= 3.3, so at least 2·|(2.9, 2.2)| ≈ 7.3 m.
  EXPECT_GT(around, 7.2);
  EXPECT_LT(around, 9.0);
}

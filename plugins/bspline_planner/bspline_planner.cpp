// trajectory_planner "bspline": the trajectory generation of "Flying to Image-Specified Objects:
// 3D Quadrotor Navigation via Cross-Graph Memory and Viewpoint Planning" (Sec. V.B), after FUEL.
// Per decision:
//  1. the start state: the last reference's state at its commit time when the drone is on it
//     (the reference continues without a jump), else the measured state;
//  2. if the node is the one being flown to and the rest of the last reference is still clear
//     on the updated map, the rest is flown on (a replan happens when new observations put an
//     obstacle on it, or for a new node);
//  3. geometric A* on the occupancy map gives the route and a local target `horizon` metres
//     along it (FUEL plans locally too);
//  4. kinodynamic hybrid A* from the start state to the local target (front end);
//  5. a uniform cubic B-spline fitted to its samples with the start velocity and acceleration
//     fixed, optimised in Ceres (Eq. 5 + the ESDF distance term), then the feasibility pass
//     (time reallocation) so that |v| <= v_max and |a| <= a_max hold exactly;
//  6. a collision check of the result against the map; if it fails, the front end's own path,
//     then the geometric path time-parametrised from rest (astar_follower's reference), are the
//     fallbacks;
//  7. the yaw interpolated from the current yaw to the node's yaw within the yaw-rate limit
//     (the paper's choice, the default), or with `yaw: along` the camera looking ahead along
//     the flight and turning to the node's yaw as late as the rate allows.
// The drone flies `commit_time` seconds of the result and the next decision continues from there;
// after every frame of that flight the part still to be flown is checked against the updated map,
// and a new obstacle on it takes control back at once (replan_in_flight, qnav::ReferenceWatch).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "qnav/config/settings.hpp"
#include "qnav/error.hpp"
#include "qnav/planning/geometric_route.hpp"
#include "qnav/planning/reference_watch.hpp"
#include "qnav/planning/time_parametrization.hpp"
#include "qnav/plugin/register.hpp"
#include "qnav/stages/occupancy_map.hpp"
#include "qnav/stages/trajectory_planner.hpp"
#include "qnav/trajectory/bspline_feasibility.hpp"
#include "qnav/trajectory/bspline_optimizer.hpp"
#include "qnav/trajectory/esdf.hpp"
#include "qnav/trajectory/kinodynamic_astar.hpp"
#include "qnav/trajectory/uniform_bspline.hpp"
#include "qnav/trajectory/yaw_profile.hpp"

namespace {

using qnav::Trajectory;
using qnav::TrajectorySample;
using Vec3 = Eigen::Vector3d;

constexpr double kSampleDt = 0.05;     // seconds between samples of the delivered reference

class BsplinePlanner final : public qnav::TrajectoryPlanner {
 public:
  static qnav::ParamList parameters() {
    qnav::ParamList p = qnav::route_params();
    qnav::ParamList own{
        qnav::param<double>("horizon", 5.0, "local target this far along the geometric route, m").range(0.5, 100),
        qnav::param<double>("commit_time", 1.5,
                            "seconds flown before the next decision (0: fly each plan to its end and stop)")
            .range(0.0, 100),
        qnav::param<double>("knot_interval", 0.2, "B-spline knot interval, s").range(0.02, 2.0),
        qnav::param<double>("lambda_jerk", 1.0, "Eq. 5 lambda_j").range(0.0, 1e9),
        qnav::param<double>("lambda_velocity", 100.0, "Eq. 5 lambda_v").range(0.0, 1e9),
        qnav::param<double>("lambda_acceleration", 100.0, "Eq. 5 lambda_a").range(0.0, 1e9),
        qnav::param<double>("lambda_distance", 1000.0, "ESDF distance term weight (FUEL's)").range(0.0, 1e9),
        qnav::param<double>("safe_distance", 0.5, "the distance term pushes the curve this far from obstacles, m")
            .range(0.0, 5.0),
        qnav::param<int>("max_iterations", 100, "L-BFGS iterations per optimisation (bounds its time)").range(1, 100000),
        qnav::param<double>("max_solver_time", 0.0,
                            "wall-clock cap per optimisation, s (FUEL: 0.005); 0: none. A cap makes the result "
                            "depend on the machine's speed, so episodes are no longer reproducible")
            .range(0.0, 10),
        qnav::param<double>("esdf_margin", 1.0, "the ESDF window grows this far around the plan, m").range(0.2, 10),
        qnav::param<double>("max_tau", 0.6, "hybrid A* primitive duration, s").range(0.05, 5),
        qnav::param<double>("time_weight", 10.0, "hybrid A* rho: cost = rho T + integral |a|^2").range(1e-3, 1e6),
        qnav::param<int>("kinodynamic_expansions", 20000, "hybrid A* gives up after this many expansions")
            .range(1, 100000000),
        qnav::param<std::string>("yaw", "early",
                                 "yaw profile to the node's yaw: early (turn at the rate limit from the start, then "
                                 "hold: the camera faces the node's view soon), spread (turn evenly over the flight) or "
                                 "along (look where the drone will be 1 s ahead while that is yaw_along_speed x 1 s away or "
                                 "more, and turn to the node's yaw as late as the rate limit allows: the map ahead is "
                                 "seen before it is flown)")
            .one_of({"early", "spread", "along"}),
        qnav::param<double>("yaw_along_speed", 0.5, "(yaw: along) the horizontal speed from which the camera looks "
                                                    "along the flight, m/s")
            .range(0.0, 10),
        qnav::param<double>("tracking_tolerance", 0.2,
                            "continue the last reference when the drone is this close to it, m")
            .range(0.0, 10),
        qnav::param<double>("emergency_braking", 1.0,
                            "when no stop (straight or steering) at agent.a_max is clear, a steering stop at this "
                            "multiple of a_max (a vehicle's thrust margin above its planning limit, e.g. 1.5; 1: never "
                            "beyond a_max, every reference within the limits)")
            .range(1.0, 10.0),
        qnav::param<bool>("replan_in_flight", true,
                          "check the part of the reference still to be flown after every frame and take control "
                          "back at once when the map puts a new obstacle on it (FUEL's replanning); false: a "
                          "committed reference is checked only at the next decision"),
    };
    p.insert(p.end(), own.begin(), own.end());
    return p;
  }

  BsplinePlanner(const qnav::Params& p, const qnav::PluginContext& ctx)
      : horizon_(p.get_double("horizon")),
        commit_time_(p.get_double("commit_time")),
        knot_interval_(p.get_double("knot_interval")),
        esdf_margin_(p.get_double("esdf_margin")),
        tracking_tolerance_(p.get_double("tracking_tolerance")),
        yaw_mode_(p.get<std::string>("yaw")),
        yaw_along_speed_(p.get_double("yaw_along_speed")),
        emergency_braking_(p.get_double("emergency_braking")),
        replan_in_flight_(p.get<bool>("replan_in_flight")) {
    const qnav::AgentSettings& agent = ctx.settings->agent;
    route_ = qnav::route_options(p, *ctx.settings);
    // The same ball as the plan's own check (body radius + margin, from voxel boxes).
    watch_ = qnav::ReferenceWatch({route_.safety.radius, 0.5 * ctx.settings->map.resolution});
    v_max_ = agent.v_max;
    a_max_ = agent.a_max;
    yaw_rate_max_ = agent.yaw_rate_max_deg * M_PI / 180.0;
    timing_.v_max = v_max_;
    timing_.a_max = a_max_;
    timing_.yaw_rate_max = yaw_rate_max_;
    timing_.limit_corner_acceleration = true;  // the geometric fallback stays within a_max too
    opt_.v_max = v_max_;
    opt_.a_max = a_max_;
    opt_.weights.jerk = p.get_double("lambda_jerk");
    opt_.weights.velocity = p.get_double("lambda_velocity");
    opt_.weights.acceleration = p.get_double("lambda_acceleration");
    opt_.weights.distance = p.get_double("lambda_distance");
    opt_.safe_distance = p.get_double("safe_distance");
    opt_.max_iterations = p.get_int("max_iterations");
    const double cap = p.get_double("max_solver_time");
    opt_.max_solver_time = cap > 0 ? cap : 1e9;
    kino_.v_max = v_max_ / std::sqrt(3.0) * 1.5;  // per-axis limit; the B-spline pass enforces |v|
    kino_.v_max = std::min(kino_.v_max, v_max_);
    kino_.a_max = a_max_ / std::sqrt(3.0) * 1.5;
    kino_.a_max = std::min(kino_.a_max, a_max_);
    kino_.max_tau = p.get_double("max_tau");
    kino_.time_weight = p.get_double("time_weight");
    kino_.max_expansions = static_cast<size_t>(p.get_int("kinodynamic_expansions"));
    kino_.resolution = ctx.settings->map.resolution;
    esdf_options_.unknown_is_occupied = !route_.safety.unknown_is_free;
    esdf_options_.max_distance = std::max(2.0, opt_.safe_distance + 0.5);
  }

  ~BsplinePlanner() override { reset(); }

  void reset() override {
    if (std::getenv("QNAV_DEBUG_PLANNER"))
      std::fprintf(stderr,
                   "bspline: optimised %d continued %d front_end_only %d braked %d geometric %d front_end_failures %d "
                   "interrupted %d\n",
                   stats_.optimised, stats_.continued, stats_.front_end_only, stats_.braked, stats_.geometric,
                   stats_.front_end_failures, stats_.interrupted);
    last_.samples.clear();
    watch_.forget();
    stats_ = {};
  }

  Trajectory plan(const qnav::PlannerInput& in) override {
    braking_ = false;
    Trajectory t = plan_reference(in);
    // A braking reference is the last resort already: it is flown to rest, never interrupted
    // (replanning from part way through it leaves only worse options, e.g. the geometric
    // fallback's reference from rest while the drone still moves).
    if (replan_in_flight_ && in.map && t.samples.size() >= 2 && !braking_)
      watch_.watch(t, *in.map);
    else
      watch_.forget();
    return t;
  }

  // The in-flight check: the rest of the reference against the map after every frame.
  bool still_clear(const Trajectory& flying, double elapsed, const qnav::OccupancyMap* map) override {
    if (!replan_in_flight_ || !map || watch_.still_clear(flying, elapsed, *map)) return true;
    ++stats_.interrupted;
    debug("new obstacle on the reference " + std::to_string(elapsed) + " s into its flight: replanning");
    // The drone is not where the reference's commit time would have put it: the next plan
    // starts from the measured state, and nothing of this reference is continued.
    last_.samples.clear();
    watch_.forget();
    return false;
  }

 private:
  Trajectory plan_reference(const qnav::PlannerInput& in) {
    if (!in.map) return {};
    const qnav::OccupancyMap& map = *in.map;
    qnav::MapSafety safety = route_.safety;
    safety.start = in.start.position;
    // The body must fit everywhere along a reference, except that a drone which is already too
    // near something (new observations, tracking error) may fly out of it: while the reference
    // is still within escape_radius of the start and does not fit, it must not get nearer to
    // an obstacle than the start is (the ESDF decides; computed below before any check).
    const double start_clearance_unset = -1e9;
    double start_clearance = start_clearance_unset;
    auto fits = [&](const Vec3& p) {
      if (qnav::body_fits(map, p, safety)) return true;
      if (start_clearance == start_clearance_unset || (p - in.start.position).norm() > route_.escape_radius) return false;
      return esdf_.distance(p) >= start_clearance - 1e-3;
    };

    const double yaw_start = in.start.yaw();
    // 1. Start state.
    qnav::BoundaryState start{in.start.position, in.start_velocity, in.start_acceleration};
    const TrajectorySample* on = committed_sample();
    if (on && (on->position - in.start.position).norm() <= tracking_tolerance_)
      start = {on->position, on->velocity, on->acceleration};

    // 2. Continue the last reference while it is clear and aims at the same node.
    if (on && same_goal(in.goal) && (on->position - in.start.position).norm() <= tracking_tolerance_) {
      Trajectory rest = remainder();
      if (rest.samples.size() >= 2 && std::all_of(rest.samples.begin(), rest.samples.end(),
                                                  [&](const TrajectorySample& s) { return fits(s.position); })) {
        ++stats_.continued;
        return deliver(std::move(rest), in.goal, rest_is_final_, nullptr);
      }
    }

    // 3. Route and local target.
    const qnav::Route route = qnav::geometric_route(map, start.position, in.goal.position, route_);
    if (route.path.empty()) {
      if (std::getenv("QNAV_DEBUG_PLANNER"))
        debug(std::string("no geometric route (the start ") +
              (qnav::body_fits(map, start.position, safety) ? "fits" : "does not fit") + ")");
      return {};
    }
    bool cut = false;
    const std::vector<Vec3> local = qnav::path_prefix(route.path, horizon_, &cut);
    const bool final_leg = route.reached && !cut;
    const Vec3 target = local.back();

    // The ESDF over the window of this plan (unknown space as obstacles unless planning
    // optimistically): the front end's safety test and the optimiser's distance term.
    Eigen::AlignedBox3d window(start.position, start.position);
    for (const Vec3& p : local) window.extend(p);
    window.min() -= Vec3::Constant(esdf_margin_);
    window.max() += Vec3::Constant(esdf_margin_);
    esdf_.compute(map, window, esdf_options_);
    const Eigen::AlignedBox3d inside = esdf_.bounds();
    start_clearance = esdf_.distance(start.position);
    auto safe = [&](const Vec3& p) {
      if (!inside.contains(p) || p.z() < safety.min_z || p.z() > safety.max_z) return false;
      // The ESDF measures from voxel centres and body_fits from voxel boxes: half a voxel more
      // makes the two agree beside a wall (the final check, body_fits, decides at edges).
      if (esdf_.distance(p) >= safety.radius + 0.5 * map.resolution()) return true;
      // Near the start unknown space is allowed (the body is there): ask the map itself.
      return (p - safety.start).norm() <= safety.free_start_radius && fits(p);
    };

    // 4. Front end.
    const qnav::KinodynamicResult kino =
        qnav::kinodynamic_astar(start.position, start.velocity, start.acceleration, target, Vec3::Zero(), safe, kino_,
                                knot_interval_);
    std::vector<Vec3> seed;
    double interval = knot_interval_;
    if (!kino.empty() && kino.positions.size() >= 2) {
      seed = kino.positions;
      // The front end's samples divide its duration; a path of one sample step to a target
      // beside the start can last microseconds, and a spline fitted over that flies at
      // thousands of m/s. Half the nominal interval at least: the seed is then slower than the
      // front end's, which the optimiser and the feasibility pass may shorten again.
      interval = std::max(kino.sample_dt, 0.5 * knot_interval_);
    } else {
      ++stats_.front_end_failures;
      seed = resample(qnav::time_parametrize(local, in.start.yaw(), in.start.yaw(), timing_), knot_interval_);
    }

    // 5. B-spline: fit, optimise, make feasible; 6. check against the map. A spline that still
    // touches an obstacle is optimised again with the distance term ten times heavier (FUEL
    // re-optimises a colliding result too), at most twice.
    if (seed.size() >= 2) {
      try {
        const qnav::UniformBspline fitted =
            qnav::UniformBspline::fit(seed, interval, start.velocity, start.acceleration, Vec3::Zero(), Vec3::Zero());
        const qnav::DistanceQuery distance = [this](const Vec3& p, Vec3* g) { return esdf_.distance(p, g); };
        qnav::BsplineOptimizerOptions o = opt_;
        for (int round = 0; round < 3; ++round, o.weights.distance *= 10) {
          qnav::UniformBspline spline = fitted;
          qnav::optimize_bspline(spline, distance, o);
          const qnav::FeasibilityResult feasible = qnav::enforce_feasibility(spline, distance, o);
          if (!feasible.feasible) {
            debug("infeasible after " + std::to_string(feasible.reallocations) + " reallocations");
            break;  // a heavier distance term does not make it feasible
          }
          Trajectory t = sample(spline);
          if (clear(t, fits)) {
            ++stats_.optimised;
            return deliver(std::move(t), in.goal, final_leg, &yaw_start);
          }
          debug("optimised spline collides, round " + std::to_string(round));
        }
      } catch (const qnav::Error& e) {
        // A degenerate seed (all points equal, NaN from a broken map) falls through to the fallbacks.
        debug(e.what());
      }
    }
    // Fallback 1: the front end's own path when it is within the limits (its per-axis limits
    // may exceed |v| <= v_max, so check).
    if (!kino.empty()) {
      Trajectory t = from_front_end(kino);
      if (within_limits(t) && clear(t, fits)) {
        ++stats_.front_end_only;
        return deliver(std::move(t), in.goal, final_leg, &yaw_start);
      }
    }
    // Fallback 2, a moving drone: brake along the current velocity at a_max to a stop (where
    // that is clear), then decide again from rest. Starting a reference from rest while moving
    // would make the tracker brake at its own limits in whatever direction the error points.
    // A new obstacle seen late (a door frame coming into view at 2 m/s) may leave no clear
    // straight stop at a_max: then a stop that steers while it brakes, within a_max, then at
    // the vehicle's margin above it, before the geometric path from rest, which the tracker
    // cannot follow from speed (stop 25's one collision).
    if (start.velocity.norm() > 0.1) {
      Trajectory brake = braking(start, a_max_);
      if (clear(brake, fits)) {
        ++stats_.braked;
        debug("braking to a stop");
        braking_ = true;
        return deliver(std::move(brake), in.goal, true, &yaw_start, true);
      }
      // Steering while braking, within a_max first; beyond it only when nothing within is clear.
      std::vector<double> decelerations{a_max_};
      if (emergency_braking_ > 1.0) decelerations.push_back(emergency_braking_ * a_max_);
      for (const double deceleration : decelerations) {
        brake = evasive_braking(start, deceleration, fits);
        if (brake.samples.size() < 2) continue;
        ++stats_.braked;
        debug(deceleration > a_max_ ? "evasive braking beyond a_max" : "evasive braking");
        braking_ = true;
        return deliver(std::move(brake), in.goal, true, &yaw_start, true);
      }
    }
    // Fallback 3: the geometric path from rest (astar_follower's reference), flown to its end.
    ++stats_.geometric;
    if (std::getenv("QNAV_DEBUG_PLANNER")) {
      const bool start_fits = fits(start.position);
      double free_run = 0.0;
      if (start.velocity.norm() > 1e-3)
        for (; free_run < 3.0 && fits(start.position + start.velocity.normalized() * free_run); free_run += 0.05) {}
      debug("geometric fallback at speed " + std::to_string(start.velocity.norm()) + " (start fits: " +
            std::to_string(start_fits) + ", clear run along the velocity " + std::to_string(free_run) + " m, start clearance " +
            std::to_string(start_clearance) + ")");
    }
    Trajectory t = qnav::time_parametrize(local, in.start.yaw(), in.goal.yaw, timing_);
    last_.samples.clear();
    return t;
  }

  struct Stats {
    int optimised = 0, continued = 0, front_end_only = 0, braked = 0, geometric = 0, front_end_failures = 0,
        interrupted = 0;
  };

  static void debug(const std::string& what) {
    if (std::getenv("QNAV_DEBUG_PLANNER")) std::fprintf(stderr, "bspline: %s\n", what.c_str());
  }

  // The last reference's sample at its commit time (where the drone should be now), or null.
  const TrajectorySample* committed_sample() const {
    if (last_.samples.size() < 2 || last_.commit_time <= 0) return nullptr;
    const double t0 = last_.samples.front().t;
    for (const TrajectorySample& s : last_.samples)
      if (s.t - t0 >= last_.commit_time - 1e-9) return &s;
    return nullptr;
  }

  bool same_goal(const qnav::Viewpoint& g) const {
    return (g.position - last_goal_.position).norm() < 1e-6 &&
           std::abs(qnav::wrap_angle(g.yaw - last_goal_.yaw)) < 1e-6;
  }

  // What is left of the last reference after its commit time, shifted to start at t = 0.
  Trajectory remainder() const {
    Trajectory rest;
    const double t0 = last_.samples.front().t;
    double from = -1;
    for (const TrajectorySample& s : last_.samples) {
      if (s.t - t0 < last_.commit_time - 1e-9) continue;
      if (from < 0) from = s.t;
      TrajectorySample r = s;
      r.t -= from;
      rest.samples.push_back(r);
    }
    return rest;
  }

  // Positions every `dt` seconds along a time-parametrised reference.
  static std::vector<Vec3> resample(const Trajectory& t, double dt) {
    std::vector<Vec3> out;
    if (t.samples.empty()) return out;
    const double t0 = t.samples.front().t, T = t.duration();
    const int n = std::max(1, static_cast<int>(std::ceil(T / dt)));
    size_t j = 0;
    for (int k = 0; k <= n; ++k) {
      const double tk = t0 + T * k / n;
      while (j + 1 < t.samples.size() && t.samples[j + 1].t < tk) ++j;
      const TrajectorySample& a = t.samples[j];
      const TrajectorySample& b = t.samples[std::min(j + 1, t.samples.size() - 1)];
      const double f = b.t > a.t ? std::clamp((tk - a.t) / (b.t - a.t), 0.0, 1.0) : 0.0;
      out.push_back(a.position + f * (b.position - a.position));
    }
    return out;
  }

  static Trajectory sample(const qnav::UniformBspline& s) {
    Trajectory t;
    const double T = s.duration();
    const int n = std::max(1, static_cast<int>(std::ceil(T / kSampleDt)));
    for (int k = 0; k <= n; ++k) {
      TrajectorySample x;
      x.t = T * k / n;
      x.position = s.position(x.t);
      x.velocity = s.velocity(x.t);
      x.acceleration = s.acceleration(x.t);
      t.samples.push_back(x);
    }
    return t;
  }

  static Trajectory from_front_end(const qnav::KinodynamicResult& k) {
    Trajectory t;
    for (size_t i = 0; i < k.positions.size(); ++i) {
      TrajectorySample x;
      x.t = k.sample_dt * static_cast<double>(i);
      x.position = k.positions[i];
      x.velocity = k.velocities[i];
      x.acceleration = i < k.accelerations.size() ? k.accelerations[i] : Vec3::Zero();
      t.samples.push_back(x);
    }
    return t;
  }

  bool within_limits(const Trajectory& t) const {
    for (const TrajectorySample& s : t.samples)
      if (s.velocity.norm() > v_max_ + 1e-9 || s.acceleration.norm() > a_max_ + 1e-9) return false;
    return true;
  }

  // Constant `deceleration` against the start velocity until at rest (the start acceleration
  // is not continued: braking is the emergency).
  static Trajectory braking(const qnav::BoundaryState& start, double deceleration) {
    Trajectory t;
    const double v0 = start.velocity.norm();
    const Vec3 dir = start.velocity / v0;
    const double T = v0 / deceleration;
    const int n = std::max(2, static_cast<int>(std::ceil(T / kSampleDt)));
    for (int k = 0; k <= n; ++k) {
      TrajectorySample x;
      x.t = T * k / n;
      const double v = v0 - deceleration * x.t;
      x.position = start.position + dir * (v0 * x.t - 0.5 * deceleration * x.t * x.t);
      x.velocity = dir * v;
      x.acceleration = k < n ? Vec3(-dir * deceleration) : Vec3::Zero();
      t.samples.push_back(x);
    }
    return t;
  }

  // A stop at `deceleration` that steers while it brakes: a constant acceleration of that size
  // in one of a set of directions (each with a component against the velocity) until the
  // speed is smallest, then straight braking; the clear one whose samples keep the largest
  // ESDF distance, or no samples when none is clear. The straight stop is among them.
  template <class Fits>
  Trajectory evasive_braking(const qnav::BoundaryState& start, double deceleration, const Fits& fits) const {
    const Vec3 v0 = start.velocity;
    std::vector<Vec3> directions{-v0.normalized()};
    for (int e = -1; e <= 1; ++e)
      for (int k = 0; k < 16; ++k) {
        const double az = 2 * M_PI * k / 16, el = e * M_PI / 6;
        directions.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      }
    Trajectory best;
    double best_clearance = -1e9;
    for (const Vec3& d : directions) {
      const Vec3 a = d * deceleration;
      if (a.dot(v0) >= -1e-9) continue;  // must slow the drone down
      const double t1 = -v0.dot(a) / a.squaredNorm();  // the speed is smallest here
      Trajectory t;
      const int n1 = std::max(2, static_cast<int>(std::ceil(t1 / kSampleDt)));
      for (int k = 0; k <= n1; ++k) {
        TrajectorySample x;
        x.t = t1 * k / n1;
        x.position = start.position + v0 * x.t + 0.5 * a * x.t * x.t;
        x.velocity = v0 + a * x.t;
        x.acceleration = a;
        t.samples.push_back(x);
      }
      const TrajectorySample turn = t.samples.back();
      if (turn.velocity.norm() > 1e-6) {
        qnav::BoundaryState rest{turn.position, turn.velocity, Vec3::Zero()};
        Trajectory stop = braking(rest, deceleration);
        for (size_t k = 1; k < stop.samples.size(); ++k) {
          stop.samples[k].t += turn.t;
          t.samples.push_back(stop.samples[k]);
        }
      } else {
        t.samples.back().acceleration.setZero();
      }
      if (!clear(t, fits)) continue;
      double c = 1e9;
      for (const auto& x : t.samples) c = std::min(c, esdf_.distance(x.position));
      if (c > best_clearance) best_clearance = c, best = std::move(t);
    }
    return best;
  }

  // Every 5 cm of the reference keeps the body clear of occupied (and unknown) voxels.
  template <class Fits>
  static bool clear(const Trajectory& t, const Fits& fits) {
    for (size_t i = 0; i < t.samples.size(); ++i) {
      if (!fits(t.samples[i].position)) return false;
      if (i == 0) continue;
      const Vec3 a = t.samples[i - 1].position, b = t.samples[i].position;
      const int n = static_cast<int>(std::ceil((b - a).norm() / 0.05));
      for (int k = 1; k < n; ++k)
        if (!fits(a + (b - a) * (static_cast<double>(k) / n))) return false;
    }
    return true;
  }

  // Adds the yaw profile from `yaw_start` (null: keep the reference's own, a continued one) and
  // the commit time, and remembers the reference for the next decision.
  Trajectory deliver(Trajectory t, const qnav::Viewpoint& goal, bool final_leg, const double* yaw_start,
                     bool stop = false) {
    if (yaw_start) add_yaw(t, *yaw_start, stop ? *yaw_start : goal.yaw);
    // The last leg is flown to its end (the drone stops at the node); others for commit_time.
    t.commit_time = stop || (final_leg && t.duration() <= commit_time_ + 1.0) ? 0.0 : commit_time_;
    last_ = t;
    last_goal_ = goal;
    rest_is_final_ = final_leg;
    if (t.commit_time == 0.0) last_.samples.clear();  // flown to the end: nothing to continue
    return t;
  }

  // The reference's position at `tt` seconds from its start (linear between samples).
  static Vec3 position_at(const Trajectory& t, double tt) {
    const auto& s = t.samples;
    const double at = s.front().t + tt;
    const auto it = std::lower_bound(s.begin(), s.end(), at, [](const TrajectorySample& a, double x) { return a.t < x; });
    if (it == s.begin()) return s.front().position;
    if (it == s.end()) return s.back().position;
    const TrajectorySample& b = *it;
    const TrajectorySample& a = *(it - 1);
    const double f = b.t > a.t ? (at - a.t) / (b.t - a.t) : 0.0;
    return a.position + f * (b.position - a.position);
  }

  void add_yaw(Trajectory& t, double yaw_start, double yaw_goal) const {
    const double T = t.duration();
    // early: the shortest turn the rate allows (plan_yaw stretches a duration of 0 to it);
    // spread: over the whole flight, as the paper's "interpolating from the current yaw";
    // along: the direction of travel, then the node's yaw at the end.
    const qnav::YawProfile yaw =
        yaw_mode_ == "along"
            ? qnav::plan_yaw_along(yaw_start, yaw_goal, T, [&t](double tt) { return position_at(t, tt); }, yaw_rate_max_,
                                   kSampleDt, yaw_along_speed_)
            : qnav::plan_yaw(yaw_start, yaw_goal, yaw_mode_ == "early" ? 0.0 : T, yaw_rate_max_, kSampleDt);
    // Hold the end position while a turn longer than the flight finishes, to the profile's end
    // (the last step shorter when the turn does not end on the sample grid).
    const double t0 = t.samples.front().t;
    auto hold = [&t](double tt) {
      TrajectorySample s = t.samples.back();
      s.t = tt;
      s.velocity.setZero();
      s.acceleration.setZero();
      t.samples.push_back(s);
    };
    for (double tt = T + kSampleDt; tt <= yaw.duration() + 1e-9; tt += kSampleDt) hold(t0 + tt);
    if (yaw.duration() > t.duration() + 1e-6) hold(t0 + yaw.duration());
    for (size_t i = 0; i < t.samples.size(); ++i) {
      t.samples[i].yaw = yaw.at(t.samples[i].t - t0);
      t.samples[i].yaw_rate =
          i == 0 ? 0.0
                 : qnav::wrap_angle(yaw.at(t.samples[i].t - t0) - yaw.at(t.samples[i - 1].t - t0)) /
                       std::max(1e-9, t.samples[i].t - t.samples[i - 1].t);
    }
    if (t.samples.size() > 1) t.samples.front().yaw_rate = t.samples[1].yaw_rate;
  }

  double horizon_, commit_time_;
  double knot_interval_, esdf_margin_, tracking_tolerance_;
  std::string yaw_mode_;
  double yaw_along_speed_;
  double emergency_braking_;  // a multiple of a_max_ for the second braking try
  bool replan_in_flight_;
  bool braking_ = false;  // the last plan is fallback 2, braking to rest
  qnav::ReferenceWatch watch_;
  double v_max_ = 2.0, a_max_ = 2.0, yaw_rate_max_ = M_PI / 2;
  qnav::RouteOptions route_;
  qnav::TimeParametrizationOptions timing_;
  qnav::BsplineOptimizerOptions opt_;
  qnav::KinodynamicOptions kino_;
  qnav::EsdfOptions esdf_options_;
  qnav::Esdf esdf_;
  Trajectory last_;
  qnav::Viewpoint last_goal_;
  bool rest_is_final_ = false;
  Stats stats_;
};

}  // namespace

QNAV_REGISTER_PLUGIN(qnav::TrajectoryPlanner, BsplinePlanner, "bspline",
                     "the paper's planner: hybrid A* front end, Ceres B-spline optimisation on an ESDF, feasibility "
                     "pass, yaw profile, continuous replanning")

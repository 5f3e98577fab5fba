// Quadrotor flight (qnav::sim::fly) against hand-built walls: collisions, clearance, thin walls, path length, frame rate.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "qnav/planning/time_parametrization.hpp"
#include "qnav/sim/flight.hpp"
#include "qnav/sim/renderer.hpp"

namespace qnav::sim {
namespace {

// A wall slab over x in [x0, x0 + thickness], y in [-2, 2], z in [0, 3], as a closed box mesh.
std::shared_ptr<TriMesh> wall_mesh(float x0, float thickness) {
  auto m = std::make_shared<TriMesh>();
  m->materials.push_back(Material{});
  const Eigen::Vector3f lo(x0, -2.0f, 0.0f), hi(x0 + thickness, 2.0f, 3.0f);
  for (int k = 0; k < 8; ++k)
    m->positions.emplace_back(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
  const int faces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
  for (const auto& f : faces) {
    m->triangles.emplace_back(f[0], f[1], f[2]);
    m->triangles.emplace_back(f[0], f[2], f[3]);
  }
  m->triangle_material.assign(m->triangles.size(), 0);
  m->triangle_instance.assign(m->triangles.size(), -1);
  return m;
}

struct World {
  explicit World(float x0 = 2.0f, float thickness = 0.1f) : renderer(wall_mesh(x0, thickness), {}) {}
  Renderer renderer;
  ClearanceQuery query() const {
    return [this](const Eigen::Vector3d& p, double cap) {
      return static_cast<double>(renderer.distance(p.cast<float>(), static_cast<float>(cap)));
    };
  }
};

Trajectory straight(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double v_max = 2.0) {
  TimeParametrizationOptions o;
  o.v_max = v_max;
  o.a_max = 2.0;
  return time_parametrize({a, b}, 0.0, 0.0, o);
}

QuadrotorState at(const Eigen::Vector3d& p) {
  QuadrotorState s;
  s.position = p;
  return s;
}

TEST(Flight, StraightThroughAWallCollidesOnTheNearSide) {
  const World w;
  FlightOptions o;  // body radius 0.2, dt 5 ms
  const Trajectory ref = straight({0, 0, 1}, {4, 0, 1});
  const FlightResult r = fly(at({0, 0, 1}), ref, o, w.query());
  ASSERT_TRUE(r.collided);
  EXPECT_LT(r.collision_point.x(), 2.0) << "the wall's near plane is x = 2";
  // Conservative advancement stops the body at contact: its clearance there is the body radius
  // (not up to one integration step less).
  const double c = w.renderer.distance(r.collision_point.cast<float>(), 5.0f);
  EXPECT_LE(c, o.body_radius + 1e-4);
  EXPECT_GE(c, o.body_radius - 1e-3);
  EXPECT_NEAR(r.collision_point.y(), 0.0, 1e-6);
  EXPECT_NEAR(r.collision_point.z(), 1.0, 1e-6);
  // The flight ends there: the last frame and the final state are the collision.
  ASSERT_FALSE(r.frames.empty());
  EXPECT_LT((r.frames.back().position - r.collision_point).norm(), 1e-9);
  EXPECT_LT((r.final_state.position - r.collision_point).norm(), 1e-9);
  EXPECT_NEAR(r.path_length, r.collision_point.x(), 1e-3);
}

TEST(Flight, ReferenceBesideTheWallDoesNotCollide) {
  const World w;
  FlightOptions o;
  // Passes 0.5 m beside the wall's end at y = 2 (clearance 0.5 > body radius 0.2).
  const Trajectory ref = straight({0, 2.5, 1}, {4, 2.5, 1});
  const FlightResult r = fly(at({0, 2.5, 1}), ref, o, w.query());
  EXPECT_FALSE(r.collided);
  EXPECT_LT((r.final_state.position - Eigen::Vector3d(4, 2.5, 1)).norm(), 0.05);
  // Passing 0.25 m from the wall's edge still fits a 0.2 m body.
  const FlightResult close = fly(at({0, 2.25, 1}), straight({0, 2.25, 1}, {4, 2.25, 1}), o, w.query());
  EXPECT_FALSE(close.collided);
}

TEST(Flight, PassingCloserThanTheBodyRadiusCollides) {
  const World w;
  FlightOptions o;
  // 0.15 m from the wall's end edge (y = 2): the 0.2 m body touches it.
  const FlightResult r = fly(at({0, 2.15, 1}), straight({0, 2.15, 1}, {4, 2.15, 1}), o, w.query());
  ASSERT_TRUE(r.collided);
  EXPECT_GT(r.collision_point.x(), 1.7);
  EXPECT_LT(r.collision_point.x(), 2.1 + o.body_radius);
  // A bigger body collides on a path that a small one flies.
  FlightOptions big = o;
  big.body_radius = 0.3;
  EXPECT_TRUE(fly(at({0, 2.25, 1}), straight({0, 2.25, 1}, {4, 2.25, 1}), big, w.query()).collided);
}

TEST(Flight, StartInsideTheClearanceCollidesAtOnce) {
  const World w;
  FlightOptions o;
  const FlightResult r = fly(at({1.9, 0, 1}), straight({1.9, 0, 1}, {0, 0, 1}), o, w.query());
  EXPECT_TRUE(r.collided);
  EXPECT_LT((r.collision_point - Eigen::Vector3d(1.9, 0, 1)).norm(), 1e-12);
  EXPECT_EQ(r.path_length, 0.0);
}

TEST(Flight, ThinWallWithCoarseStepStillCollides) {
  const World w(2.0f, 0.01f);  // 1 cm thick
  FlightOptions o;
  o.dt = 0.05;  // 10 cm per step at 2 m/s
  const FlightResult r = fly(at({0, 0, 1}), straight({0, 0, 1}, {4, 0, 1}), o, w.query());
  ASSERT_TRUE(r.collided) << "tunnelled: final x " << r.final_state.position.x();
  EXPECT_LT(r.collision_point.x(), 2.0);
  // Even with 10 cm steps the collision is found at contact, 0.2 m before the wall.
  EXPECT_NEAR(r.collision_point.x(), 2.0 - o.body_radius, 1e-3);
}

TEST(Flight, ThinWallSmallBodyCoarseStepStillCollides) {
  // A body smaller than half a step: a check only after each full step could jump over the wall.
  // Start points a few millimetres apart change where the steps fall relative to the wall.
  const World w(2.0f, 0.01f);
  for (double dt : {0.02, 0.05}) {
    for (double radius : {0.02, 0.05}) {
      for (double x0 = 0.0; x0 < 0.3; x0 += 0.01) {
        FlightOptions o;
        o.dt = dt;
        o.body_radius = radius;
        const FlightResult r = fly(at({x0, 0, 1}), straight({x0, 0, 1}, {4, 0, 1}), o, w.query());
        ASSERT_TRUE(r.collided) << "dt " << dt << ", radius " << radius << ", start x " << x0
                                << ": tunnelled, final x " << r.final_state.position.x();
        EXPECT_NEAR(r.collision_point.x(), 2.0 - radius, 1e-3) << "dt " << dt << ", radius " << radius << ", start x " << x0;
      }
    }
  }
}

TEST(Flight, PathLengthAndFrameRate) {
  const World w;
  for (double rate : {10.0, 4.0}) {
    FlightOptions o;
    o.frame_rate = rate;
    const Trajectory ref = straight({0, -3, 1}, {5, -3, 1});  // clear of the wall (y in [-2, 2])
    ASSERT_NEAR(ref.length(), 5.0, 1e-9);
    const FlightResult r = fly(at({0, -3, 1}), ref, o, w.query());
    ASSERT_FALSE(r.collided);
    EXPECT_NEAR(r.path_length, ref.length(), 0.03 * ref.length());
    // The path length is the flown polyline: at least the start-to-end distance.
    EXPECT_GE(r.path_length, (r.final_state.position - Eigen::Vector3d(0, -3, 1)).norm() - 1e-9);
    ASSERT_GE(r.frames.size(), 3u);
    const double period = 1.0 / rate;
    for (size_t i = 1; i + 1 < r.frames.size(); ++i)
      EXPECT_NEAR(r.frames[i].t - r.frames[i - 1].t, period, 0.5 * o.dt + 1e-9) << "frame " << i;
    EXPECT_NEAR(r.frames.front().t, period, 0.5 * o.dt + 1e-9);
    // The last frame is the final state, no later than one period after the one before.
    EXPECT_EQ(r.frames.back().t, r.final_state.t);
    EXPECT_GT(r.frames.back().t, r.frames[r.frames.size() - 2].t);
    EXPECT_LE(r.frames.back().t - r.frames[r.frames.size() - 2].t, period + 1e-9);
    // Frame count: one per period of the flight, plus the final state.
    const double duration = r.final_state.t;
    EXPECT_NEAR(static_cast<double>(r.frames.size()), std::floor(duration * rate + 1e-6) + 1, 1.0);
    // The flight does not take much longer than the reference plus the settle time.
    EXPECT_LE(duration, ref.duration() + o.settle_time + o.dt + 1e-9);
    EXPECT_GE(duration, ref.duration() - 1e-9);
  }
}

TEST(Flight, StartTimeCarriesIntoFrames) {
  const World w;
  FlightOptions o;
  QuadrotorState s = at({0, -3, 1});
  s.t = 12.5;
  const FlightResult r = fly(s, straight({0, -3, 1}, {1, -3, 1}), o, w.query());
  ASSERT_FALSE(r.frames.empty());
  EXPECT_NEAR(r.frames.front().t, 12.6, 0.5 * o.dt + 1e-9);
  EXPECT_GT(r.final_state.t, 12.5);
}

// A constant-velocity reference of `seconds` from `p` along `v`.
Trajectory cruise(const Eigen::Vector3d& p, const Eigen::Vector3d& v, double seconds, double t0 = 0.0) {
  Trajectory t;
  for (int i = 0; i <= 20; ++i) {
    TrajectorySample s;
    s.t = t0 + seconds * i / 20.0;
    s.position = p + v * (s.t - t0);
    s.velocity = v;
    t.samples.push_back(s);
  }
  return t;
}

TEST(Flight, CommittedExecutionHandsBackAMovingDrone) {
  const World w;
  FlightOptions o;
  QuadrotorState s = at({0, -3, 1});
  s.velocity = Eigen::Vector3d(1.5, 0, 0);  // already moving as the reference does
  Trajectory ref = cruise(s.position, s.velocity, 3.0);
  ref.commit_time = 1.0;
  const FlightResult r = fly(s, ref, o, w.query());
  ASSERT_FALSE(r.collided);
  // Stopped after the commit time, not at the reference's end, and still at cruise speed.
  EXPECT_NEAR(r.final_state.t, 1.0, o.dt + 1e-9);
  EXPECT_NEAR(r.final_state.velocity.x(), 1.5, 0.02);
  EXPECT_NEAR(r.final_state.position.x(), 1.5, 0.02);
  EXPECT_NEAR(r.path_length, 1.5, 0.02);
  EXPECT_NEAR(r.max_speed, 1.5, 0.02);
  // The next execution continues from that state: no jump in position or velocity, and the
  // telemetry of both halves joins up.
  Trajectory next = cruise(r.final_state.position, r.final_state.velocity, 3.0);
  next.commit_time = 1.0;
  const FlightResult r2 = fly(r.final_state, next, o, w.query());
  ASSERT_FALSE(r2.telemetry.empty());
  EXPECT_NEAR(r2.telemetry.front().speed, 1.5, 0.02);
  EXPECT_NEAR(r2.final_state.position.x(), 3.0, 0.03);
  // Without a commit time the same reference is flown to its end (4.5 m) and held there.
  ref.commit_time = 0.0;
  const FlightResult full = fly(s, ref, o, w.query());
  EXPECT_GE(full.final_state.t, 3.0 - 1e-9);
  EXPECT_GT(full.final_state.position.x(), 4.4);
  // A commit time past the reference's end settles as a full execution does.
  ref.commit_time = 10.0;
  const FlightResult past = fly(s, ref, o, w.query());
  EXPECT_NEAR(past.final_state.t, full.final_state.t, 1e-9);
}

TEST(Flight, RecordsTheLargestSpeedAndAcceleration) {
  const World w;
  FlightOptions o;
  const Trajectory ref = straight({0, -3, 1}, {5, -3, 1});
  const FlightResult r = fly(at({0, -3, 1}), ref, o, w.query());
  double ref_v = 0, ref_a = 0;
  for (const auto& x : ref.samples) {
    ref_v = std::max(ref_v, x.velocity.norm());
    ref_a = std::max(ref_a, x.acceleration.norm());
  }
  // The tracked flight follows the time-parametrised reference closely.
  EXPECT_NEAR(r.max_speed, ref_v, 0.1);
  EXPECT_GT(r.max_acceleration, 0.5 * ref_a);
  EXPECT_LE(r.max_acceleration, 1.5 * o.a_max + 1e-9);  // the vehicle's own clamp
  // Telemetry every telemetry_period over the whole flight, its maximum the recorded one.
  ASSERT_GE(r.telemetry.size(), static_cast<size_t>(r.final_state.t / o.telemetry_period) - 1);
  double tel_v = 0;
  for (const auto& x : r.telemetry) tel_v = std::max(tel_v, x.speed);
  EXPECT_LE(tel_v, r.max_speed + 1e-12);
  EXPECT_NEAR(tel_v, r.max_speed, 0.05);
}

// The frame hook (the loop's in-flight check): a hook that flies on changes nothing, one that
// takes control back ends the flight at exactly the uninterrupted flight's state at that frame.
TEST(Flight, AHookThatFliesOnChangesNothing) {
  const World w;
  FlightOptions o;
  const Trajectory ref = straight({0, -3, 1}, {4, -3, 1});
  const FlightResult plain = fly(at({0, -3, 1}), ref, o, w.query());
  int calls = 0, lasts = 0;
  const FlightResult hooked = fly(at({0, -3, 1}), ref, o, w.query(), [&](const QuadrotorState&, double, bool last) {
    ++calls;
    lasts += last ? 1 : 0;
    return true;
  });
  ASSERT_EQ(hooked.frames.size(), plain.frames.size());
  EXPECT_EQ(calls, static_cast<int>(plain.frames.size()));
  EXPECT_EQ(lasts, 1) << "exactly one frame is the last";
  for (size_t i = 0; i < plain.frames.size(); ++i) EXPECT_EQ(hooked.frames[i].position, plain.frames[i].position) << i;
  EXPECT_EQ(hooked.final_state.position, plain.final_state.position);
  EXPECT_EQ(hooked.path_length, plain.path_length);
  EXPECT_FALSE(hooked.interrupted);
}

TEST(Flight, AnInterruptionHandsBackTheStateAtThatFrame) {
  const World w;
  FlightOptions o;
  const Trajectory ref = straight({0, -3, 1}, {4, -3, 1});
  const FlightResult plain = fly(at({0, -3, 1}), ref, o, w.query());
  ASSERT_GT(plain.frames.size(), 12u);
  const size_t k = 7;  // take control back after the 8th frame, mid-flight at speed
  std::vector<double> lengths;
  std::vector<bool> lasts;
  const FlightResult cut = fly(at({0, -3, 1}), ref, o, w.query(), [&](const QuadrotorState&, double length, bool last) {
    lengths.push_back(length);
    lasts.push_back(last);
    return lengths.size() != k + 1;
  });
  EXPECT_TRUE(cut.interrupted);
  ASSERT_EQ(cut.frames.size(), k + 1);
  EXPECT_FALSE(lasts.back()) << "the interrupted frame was not the flight's planned last";
  EXPECT_EQ(cut.final_state.position, plain.frames[k].position);
  EXPECT_EQ(cut.final_state.velocity, plain.frames[k].velocity);
  EXPECT_GT(cut.final_state.velocity.norm(), 0.5) << "handed back still moving";
  EXPECT_DOUBLE_EQ(cut.path_length, lengths.back());
  EXPECT_LT(cut.path_length, plain.path_length);
  EXPECT_NEAR(cut.path_length, (plain.frames[k].position - Eigen::Vector3d(0, -3, 1)).norm(), 1e-3);
  // Telemetry and maxima up to the frame only.
  ASSERT_FALSE(cut.telemetry.empty());
  EXPECT_LE(cut.telemetry.back().t, plain.frames[k].t + 1e-9);
  EXPECT_LE(cut.max_speed, plain.max_speed);
  // A hook refusing every frame ends the flight at the first one (a flight's last frame ends it
  // anyway, so only the frames before it can be refused).
  const FlightResult none = fly(at({0, -3, 1}), ref, o, w.query(), [](const QuadrotorState&, double, bool) { return false; });
  EXPECT_TRUE(none.interrupted);
  EXPECT_EQ(none.frames.size(), 1u);
}

}  // namespace
}  // namespace qnav::sim

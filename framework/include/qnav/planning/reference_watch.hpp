#pragma once
// The check of a reference while it is flown: FUEL replans as soon as a map update puts an
// obstacle on the remaining trajectory, and so does the paper's trajectory generation ("Flying to
// Image-Specified Objects: 3D Quadrotor Navigation via Cross-Graph Memory and Viewpoint
// Planning", Sec. V.B). Without it a committed reference is flown blind until the next decision:
// a table edge first seen 1 s into a 1.5 s commit is hit.
//
// Only *new* obstacles interrupt. A planner may hand over a reference whose first samples are
// nearer than radius to a mapped surface (a start in a pocket, an escape) — those samples are
// remembered when the reference is watched and do not count; unknown space cannot appear later,
// so what blocks a sample afterwards is an occupied voxel the map did not hold at plan time.
#include <vector>

#include "qnav/stages/occupancy_map.hpp"
#include "qnav/types/trajectory.hpp"

namespace qnav {

struct ReferenceWatchOptions {
  double radius = 0.25;   // an occupied voxel box this near a sample blocks it (body + margin), m
  double spacing = 0.05;  // a sample nearer than this to the last one tested is not tested (the balls overlap), m
};

class ReferenceWatch {
 public:
  explicit ReferenceWatch(ReferenceWatchOptions options = {});
  // A reference is handed to the vehicle on `map` as it is now: the samples that will be flown
  // before the next decision (up to the first at or past commit_time, or all for a rest-to-rest
  // reference) are selected and the ones `map` already blocks are remembered.
  void watch(const Trajectory& reference, const OccupancyMap& map);
  // After a frame `elapsed` seconds into the flight was integrated into `map`: false when a
  // sample still to be flown (from 0.2 s before `elapsed` on: the vehicle lags its reference),
  // clear at watch(), is blocked now. True while nothing is watched.
  // Throws qnav::Error for a reference other than the watched one.
  bool still_clear(const Trajectory& reference, double elapsed, const OccupancyMap& map) const;
  void forget() { tested_.clear(); }
  bool watching() const { return !tested_.empty(); }

 private:
  ReferenceWatchOptions options_;
  struct Tested {
    double t;  // seconds from the reference's start
    Eigen::Vector3d position;
    bool blocked_at_start;
  };
  std::vector<Tested> tested_;
  size_t samples_ = 0;
  double t0_ = 0.0;
};

}  // namespace qnav

#pragma once
// Cylindrical sampling of candidate viewpoints around a frontier cluster or an object (paper,
// "Action Node Set Update", after [19]): rings of radius r_min ... r_max around a vertical
// axis, samples every `spacing` metres along each ring (paper: 0.5 m), at several heights.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace qnav::exploration {

struct CylinderSampling {
  double r_min = 1.0, r_max = 2.0;
  double spacing = 0.5;          // between rings, between samples on a ring, between heights, m
  double height_span = 0.5;      // heights from axis z - span to axis z + span
};

std::vector<Eigen::Vector3d> cylinder_samples(const Eigen::Vector3d& axis_point, const CylinderSampling& s);

// Rings at horizontal distance r_min ... r_max from a box's footprint (rounded rectangles, the
// footprint grown by r), samples `spacing` apart along each ring, at heights around the box
// centre as cylinder_samples. Every sample on ring r is exactly r from the footprint, whatever
// the box's shape: around a 2 m bookcase, a circle about its centre puts the viewpoints
// facing its front 0.8 m farther from it than those at its ends.
std::vector<Eigen::Vector3d> footprint_ring_samples(const Eigen::AlignedBox3d& box, const CylinderSampling& s);

// The yaw candidates: every `step` radians around the circle, starting at `first`.
std::vector<double> yaw_candidates(double first, double step);

// |Δψ| in [0, π].
double yaw_change(double from, double to);

}  // namespace qnav::exploration

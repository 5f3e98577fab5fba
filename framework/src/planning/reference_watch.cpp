#include "qnav/planning/reference_watch.hpp"

#include <string>

#include "qnav/error.hpp"
#include "qnav/planning/map_safety.hpp"

namespace qnav {

ReferenceWatch::ReferenceWatch(ReferenceWatchOptions options) : options_(options) {
  if (!(options_.radius > 0) || !(options_.spacing >= 0))
    throw Error("reference watch: radius must be > 0 and spacing >= 0 (got " + std::to_string(options_.radius) + ", " +
                std::to_string(options_.spacing) + ")");
}

void ReferenceWatch::watch(const Trajectory& reference, const OccupancyMap& map) {
  tested_.clear();
  samples_ = reference.samples.size();
  if (samples_ < 2) return;
  t0_ = reference.samples.front().t;
  // The part flown before the next decision; the rest is checked again then (bspline's step 2).
  const double until = reference.commit_time > 0 ? reference.commit_time : reference.duration();
  const double spacing2 = options_.spacing * options_.spacing;
  for (size_t i = 0; i < samples_; ++i) {
    const TrajectorySample& s = reference.samples[i];
    const double t = s.t - t0_;
    // The first sample at or past the commit time is the last one watched: the vehicle flies
    // up to the commit time, between the sample before it and this one.
    const bool end = i + 1 == samples_ || t >= until - 1e-9;
    if (tested_.empty() || end || (s.position - tested_.back().position).squaredNorm() >= spacing2)
      tested_.push_back({t, s.position, body_class(map, s.position, options_.radius) == BodyClass::blocked});
    if (end) break;
  }
}

bool ReferenceWatch::still_clear(const Trajectory& reference, double elapsed, const OccupancyMap& map) const {
  if (tested_.empty()) return true;
  if (reference.samples.size() != samples_ || reference.samples.front().t != t0_)
    throw Error("reference watch: asked about a reference of " + std::to_string(reference.samples.size()) +
                " samples while watching one of " + std::to_string(samples_));
  // The vehicle lags its reference a little (tracking): samples up to kLag behind the reference's
  // point at `elapsed` may still lie ahead of it, so they are tested too.
  constexpr double kLag = 0.2;
  for (const Tested& s : tested_) {
    if (s.t < elapsed - kLag || s.blocked_at_start) continue;  // flown already, or the planner's own exception
    if (body_class(map, s.position, options_.radius) == BodyClass::blocked) return false;
  }
  return true;
}

}  // namespace qnav

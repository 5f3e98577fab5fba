// The free-space keys of one ray through an OctoMap tree, walked one at a time: the keys that
// OcTreeBaseImpl::computeRayKeys puts in its KeyRay, in the same order, without the KeyRay.
//
// computeRayKeys is Amanatides & Woo's 3D DDA ("A Fast Voxel Traversal Algorithm for Ray
// Tracing", 1987) in OctoMap's float and double arithmetic. The walk below repeats that
// arithmetic operation for operation (the direction and its length in float, the crossing
// distances in double, the same tie-breaking between axes and the same two ends: the end's
// key, or a crossing beyond the ray's length), so each step lands on the same key. What it
// saves is the KeyRay: a caller that only looks at each key once (the octomap plugin marks it
// free) no longer writes every key to a vector and reads it back. Checked against
// computeRayKeys key for key in MapBackends.OctomapRayWalkGivesComputeRayKeysKeys.
#pragma once

#include <octomap/OcTreeKey.h>
#include <octomap/octomap_types.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace qnav::octomap_ray {

// Calls visit(key, axis, step) for each key of computeRayKeys(origin, end) in order: axis -1
// (step 0) for the first key, the origin's; then the axis (0-2) along which the walk stepped
// from the key before and the step's sign (+1 or -1), so a caller can move an index of its own
// along with the key. key_origin is the
// tree's key of `origin` (coordToKeyChecked succeeded on it). Returns false where
// computeRayKeys does (the end outside the tree); the keys are then not visited.
template <class Tree, class Visit>
bool walk_ray(const Tree& tree, const octomap::point3d& origin, const octomap::OcTreeKey& key_origin,
              const octomap::point3d& end, Visit&& visit) {
  octomap::OcTreeKey key_end;
  if (!tree.coordToKeyChecked(end, key_end)) return false;
  if (key_origin == key_end) return true;  // one voxel: no free key
  visit(key_origin, -1, 0);

  octomap::point3d direction = end - origin;
  const float length = static_cast<float>(direction.norm());
  direction /= length;
  const double resolution = tree.getResolution();
  int step[3];
  double t_max[3], t_delta[3];
  octomap::OcTreeKey key = key_origin;
  for (int i = 0; i < 3; ++i) {
    step[i] = direction(i) > 0.0 ? 1 : (direction(i) < 0.0 ? -1 : 0);
    if (step[i] != 0) {
      // The border of the origin's voxel in the step's direction.
      double border = tree.keyToCoord(key[i]);
      border += static_cast<float>(step[i] * resolution * 0.5);
      t_max[i] = (border - origin(i)) / direction(i);
      t_delta[i] = resolution / std::fabs(direction(i));
    } else {
      t_max[i] = std::numeric_limits<double>::max();
      t_delta[i] = std::numeric_limits<double>::max();
    }
  }
  // The crossing distances in three variables rather than an array indexed by the axis: the
  // same additions and comparisons, kept in registers (the array cost a store and a reload per
  // step). Keys as ints, stored back as OctoMap's 16-bit keys for the visit.
  double tx = t_max[0], ty = t_max[1], tz = t_max[2];
  const double dx = t_delta[0], dy = t_delta[1], dz = t_delta[2];
  int kx = key[0], ky = key[1], kz = key[2];
  const int ex = key_end[0], ey = key_end[1], ez = key_end[2];
  const double len = length;
  for (;;) {
    // The axis whose border is crossed first (ties go to the higher axis, as in OctoMap).
    int axis;
    if (tx < ty) {
      if (tx < tz) {
        kx += step[0];
        tx += dx;
        axis = 0;
      } else {
        kz += step[2];
        tz += dz;
        axis = 2;
      }
    } else if (ty < tz) {
      ky += step[1];
      ty += dy;
      axis = 1;
    } else {
      kz += step[2];
      tz += dz;
      axis = 2;
    }
    key[0] = static_cast<octomap::key_type>(kx);
    key[1] = static_cast<octomap::key_type>(ky);
    key[2] = static_cast<octomap::key_type>(kz);
    if (key[0] == static_cast<octomap::key_type>(ex) && key[1] == static_cast<octomap::key_type>(ey) &&
        key[2] == static_cast<octomap::key_type>(ez))
      return true;
    // Past the ray's length without meeting the end's key (rounding): stop, as OctoMap does.
    if (std::min(std::min(tx, ty), tz) > len) return true;
    visit(key, axis, step[axis]);
  }
}

}  // namespace qnav::octomap_ray

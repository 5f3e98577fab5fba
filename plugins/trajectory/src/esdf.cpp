// The ESDF of the trajectory optimisation ("Flying to Image-Specified Objects: 3D Quadrotor
// Navigation via Cross-Graph Memory and Viewpoint Planning", Sec. V.B, after FUEL): the exact
// squared Euclidean distance transform by Felzenszwalb & Huttenlocher's lower envelope of
// parabolas, one axis at a time (x, y, z), as FUEL's SDFMap computes it. Two transforms: to the
// obstacle voxels (the positive half) and to the others (the negative half).
#include "qnav/trajectory/esdf.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "qnav/error.hpp"
#include "qnav/mapping/voxel_traversal.hpp"

namespace qnav {
namespace {

// "No site on this line (yet)". Squared distances in voxel units stay far below it: at most
// 3 * 16384^2 with the per-axis limit compute() enforces.
constexpr std::int32_t kFar = std::numeric_limits<std::int32_t>::max();
constexpr int kMaxAxisVoxels = 16384;
constexpr double kMaxVoxels = 1e8;
constexpr double kMaxKey = 1 << 30;             // keys stay well inside int
constexpr int kTile = 32;                        // lines transposed together in the y and z passes
constexpr std::int32_t kMaxRootTable = 1 << 18;  // squared voxel distances with a table of roots
// obstacle_ flags: an obstacle voxel; a voxel with a face neighbour of the other kind.
constexpr std::uint8_t kObstacle = 1, kBoundary = 2;

std::string text(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(9);
  s << '(' << v.x() << ", " << v.y() << ", " << v.z() << ')';
  return s.str();
}

std::string text(const Eigen::AlignedBox3d& b) { return "[" + text(b.min()) + " .. " + text(b.max()) + "]"; }

// d[x] = min over the sites q (f[q] <= keep) of (x - q)^2 + f[q], or kFar where that exceeds
// `keep` (or there is no site). hull: the parabolas of the lower envelope, each with its site v,
// h = f[v] + v^2, and the breakpoint zn / zd (zd > 0) from which it is the lowest. Breakpoints
// are kept as fractions and compared by cross-multiplication in 64-bit integers (products stay
// below 2^46): exact, and no division in the inner loop, which dominated the run time.
void lower_envelope(const std::int32_t* f, int n, std::int32_t keep, std::int32_t* d, Esdf::HullPiece* hull) {
  int q = 0;
  while (q < n && f[q] > keep) ++q;
  if (q == n) {
    std::fill(d, d + n, kFar);
    return;
  }
  int k = 0;
  hull[0] = {static_cast<std::int64_t>(f[q]) + static_cast<std::int64_t>(q) * q, 0, 1, q};
  for (++q; q < n; ++q) {
    if (f[q] > keep) continue;
    const std::int64_t hq = static_cast<std::int64_t>(f[q]) + static_cast<std::int64_t>(q) * q;
    std::int64_t num, den;
    // Pops the parabolas the new one is below from their breakpoint on; the first parabola
    // (breakpoint -inf) is never popped.
    for (;;) {
      const Esdf::HullPiece& top = hull[k];
      num = hq - top.h;
      den = 2 * static_cast<std::int64_t>(q - top.v);
      if (k == 0 || num * top.zd > top.zn * den) break;
      --k;
    }
    hull[++k] = {hq, num, den, q};
  }
  hull[k + 1].zn = n;  // a breakpoint no x reaches
  hull[k + 1].zd = 1;
  int j = 0;
  for (int x = 0; x < n; ++x) {
    while (hull[j + 1].zn < x * hull[j + 1].zd) ++j;
    // (x - v)^2 + f[v] = h + x (x - 2 v)
    const std::int64_t e = hull[j].h + static_cast<std::int64_t>(x) * (x - 2 * static_cast<std::int64_t>(hull[j].v));
    d[x] = e > keep ? kFar : static_cast<std::int32_t>(e);
  }
}

}  // namespace

// The capped distances make values above `keep` irrelevant: a term (x - q)^2 + f[q] with
// f[q] > keep only ever yields values that end at the cap, so such voxels are no sites for the
// next axis. Open space (the positive half) and obstacle interiors (the negative half) then
// give lines without sites, which are skipped.
void Esdf::transform_axis(int axis, std::int32_t keep, const Eigen::Vector3i& lo, const Eigen::Vector3i& count) {
  const Eigen::Vector3i& dims = grid_.dims;
  const int n = count[axis];
  const size_t sy = static_cast<size_t>(dims.x()), sz = sy * static_cast<size_t>(dims.y());
  const size_t stride = axis == 1 ? sy : sz;  // between the voxels of a line
  const int other = axis == 1 ? 2 : 1;        // the third axis
  // Lines along y or z are strided; gathering them one by one costs a cache miss per voxel.
  // Instead a tile of kTile neighbouring lines is transposed through a small buffer: reads
  // and writes of the grid stay contiguous runs along x.
  const size_t nn = static_cast<size_t>(n);
  for (int io = 0; io < count[other]; ++io)
    for (int x0 = 0; x0 < count.x(); x0 += kTile) {
      const int w = std::min(kTile, count.x() - x0);
      Eigen::Vector3i first = lo;
      first.x() += x0;
      first[other] += io;
      std::int32_t* base = sq_.data() + grid_.index(first);
      bool any = false;
      for (size_t i = 0; i < nn; ++i) {
        const std::int32_t* row = base + i * stride;
        for (int x = 0; x < w; ++x) {
          tile_in_[static_cast<size_t>(x) * nn + i] = row[x];
          any |= row[x] != kFar;
        }
      }
      if (!any) continue;  // common: open space (positive half), obstacle interiors (negative half)
      for (int x = 0; x < w; ++x)
        lower_envelope(tile_in_.data() + static_cast<size_t>(x) * nn, n, keep,
                       tile_out_.data() + static_cast<size_t>(x) * nn, hull_.data());
      for (size_t i = 0; i < nn; ++i) {
        std::int32_t* row = base + i * stride;
        for (int x = 0; x < w; ++x) row[x] = tile_out_[static_cast<size_t>(x) * nn + i];
      }
    }
}

void Esdf::squared_distances(std::uint8_t site_flags, std::int32_t keep, const Eigen::Vector3i& lo,
                             const Eigen::Vector3i& count) {
  // Along x the input is 0 at sites and infinite elsewhere, where the lower envelope reduces to
  // the distance to the nearest site of the row: two sweeps, no parabolas.
  const int nx = count.x();
  const int far = std::numeric_limits<int>::max() / 4;
  for (int z = lo.z(); z < lo.z() + count.z(); ++z)
    for (int y = lo.y(); y < lo.y() + count.y(); ++y) {
      const size_t start = grid_.index(Eigen::Vector3i(lo.x(), y, z));
      const std::uint8_t* o = obstacle_.data() + start;
      std::int32_t* out = sq_.data() + start;
      int last = -far;
      for (int x = 0; x < nx; ++x) {
        if (o[x] == site_flags) last = x;
        line_d_[static_cast<size_t>(x)] = x - last;
      }
      last = far;
      for (int x = nx - 1; x >= 0; --x) {
        if (o[x] == site_flags) last = x;
        const std::int64_t gap = std::min<std::int64_t>(line_d_[static_cast<size_t>(x)], last - x);
        const std::int64_t e = gap * gap;
        out[x] = e > keep ? kFar : static_cast<std::int32_t>(e);
      }
    }
  if (count.y() > 1) transform_axis(1, keep, lo, count);
  if (count.z() > 1) transform_axis(2, keep, lo, count);
}

// The nearest obstacle voxel to a free voxel always touches free space across a face: stepping
// from it towards the free voxel along its largest coordinate difference gets strictly nearer,
// so that neighbour is not an obstacle. Likewise the other way round. Only these boundary
// voxels are sites, which thins the negative half's sites (all free space) down to the free
// voxels on obstacle surfaces without changing any value that is used; and a boundary obstacle
// voxel is exactly one voxel deep.
size_t Esdf::mark_boundary() {
  const Eigen::Vector3i& dims = grid_.dims;
  const size_t sy = static_cast<size_t>(dims.x()), sz = sy * static_cast<size_t>(dims.y()), size = grid_.size();
  std::uint8_t* o = obstacle_.data();
  auto pair = [o](size_t a, size_t b) {  // branch-free: surfaces are everywhere
    const auto mark = static_cast<std::uint8_t>(((o[a] ^ o[b]) & kObstacle) * kBoundary);
    o[a] |= mark;
    o[b] |= mark;
  };
  for (size_t row = 0; row < size; row += sy)
    for (size_t i = row; i + 1 < row + sy; ++i) pair(i, i + 1);
  for (size_t slab = 0; slab < size; slab += sz)
    for (size_t i = slab; i + sy < slab + sz; ++i) pair(i, i + sy);
  for (size_t i = 0; i + sz < size; ++i) pair(i, i + sz);
  size_t interior = 0;
  for (size_t i = 0; i < size; ++i) interior += o[i] == kObstacle;
  return interior;
}

// Where the interior obstacle voxels (no free face neighbour) are few, walks along the six axis
// directions from each give an upper bound on how deep any of them lies: the distance to the
// nearest non-obstacle voxel on its own axis lines. Returns that bound (voxels) and the cells'
// bounding box, or -1 where some walk finds nothing within `radius` voxels or there are too
// many voxels to walk from (the bound is the cap then).
int Esdf::interior_depth_bound(size_t interior, int radius, Eigen::Vector3i& lo, Eigen::Vector3i& hi) const {
  const Eigen::Vector3i& dims = grid_.dims;
  lo = dims;
  hi = Eigen::Vector3i::Constant(-1);
  const bool walk = interior <= grid_.size() / 64;
  const size_t strides[3] = {1, static_cast<size_t>(dims.x()),
                             static_cast<size_t>(dims.x()) * static_cast<size_t>(dims.y())};
  int bound = 0;
  size_t i = 0;
  for (int z = 0; z < dims.z(); ++z)
    for (int y = 0; y < dims.y(); ++y)
      for (int x = 0; x < dims.x(); ++x, ++i) {
        if (obstacle_[i] != kObstacle) continue;
        const Eigen::Vector3i c(x, y, z);
        lo = lo.cwiseMin(c);
        hi = hi.cwiseMax(c);
        if (!walk) continue;
        int best = radius + 1;  // steps to the nearest non-obstacle voxel found so far
        for (int a = 0; a < 3; ++a)
          for (int dir = -1; dir <= 1; dir += 2) {
            const int room = dir > 0 ? dims[a] - 1 - c[a] : c[a];  // steps left in the window
            const int limit = std::min(best - 1, room);
            for (int step = 1; step <= limit; ++step) {
              const size_t j = dir > 0 ? i + static_cast<size_t>(step) * strides[a] : i - static_cast<size_t>(step) * strides[a];
              if (!(obstacle_[j] & kObstacle)) {
                best = step;
                break;
              }
            }
          }
        bound = std::max(bound, best);
      }
  return walk && bound <= radius ? bound : -1;
}

void Esdf::compute(const OccupancyMap& map, const Eigen::AlignedBox3d& window, const EsdfOptions& options) {
  // Everything is checked before anything is changed: a bad call keeps the previous field.
  const double res = map.resolution();
  if (!(res > 0) || !std::isfinite(res))
    throw Error("Esdf::compute: map resolution " + std::to_string(res) + " is not a positive number");
  if (!(options.max_distance > 0) || !std::isfinite(options.max_distance))
    throw Error("Esdf::compute: max_distance " + std::to_string(options.max_distance) +
                " is not a positive finite number of metres");
  if (!window.min().allFinite() || !window.max().allFinite())
    throw Error("Esdf::compute: window " + text(window) + " is not finite");
  if ((window.max().array() <= window.min().array()).any())
    throw Error("Esdf::compute: window " + text(window) + " is empty or flat (max <= min along an axis)");
  // The voxels the box overlaps with positive volume; a bound within 1e-6 voxels of a voxel
  // face counts as on it (0.3 / 0.1 is 2.9999999999999996).
  const Eigen::Array3d lo = window.min().array() / res, hi = window.max().array() / res;
  if ((lo.abs() > kMaxKey).any() || (hi.abs() > kMaxKey).any())
    throw Error("Esdf::compute: window " + text(window) + " is beyond the voxel keys of resolution " +
                std::to_string(res));
  const Eigen::Array3d key_lo = (lo + 1e-6).floor();
  const Eigen::Array3d key_hi = (hi - 1e-6).ceil().max(key_lo + 1);  // one past the last voxel
  const Eigen::Array3d count = key_hi - key_lo;
  if ((count > static_cast<double>(kMaxAxisVoxels)).any() || count.prod() > kMaxVoxels)
    throw Error("Esdf::compute: window " + text(window) + " spans " + text(count.matrix()) + " voxels at " +
                std::to_string(res) + " m; at most " + std::to_string(kMaxAxisVoxels) + " per axis and " +
                std::to_string(static_cast<long long>(kMaxVoxels)) + " in all");

  options_ = options;
  grid_.resolution = res;
  grid_.origin = (key_lo * res).matrix();
  grid_.dims = count.cast<int>().matrix();
  inv_resolution_ = 1.0 / res;
  const Eigen::Vector3i key0 = key_lo.cast<int>().matrix();
  const size_t size = grid_.size();
  const int longest = grid_.dims.maxCoeff();
  // resize() keeps the capacity: a window of the same size (the planner's) allocates nothing.
  values_.resize(size);
  obstacle_.resize(size);
  sq_.resize(size);
  line_d_.resize(static_cast<size_t>(longest));
  tile_in_.resize(static_cast<size_t>(longest) * kTile);
  tile_out_.resize(static_cast<size_t>(longest) * kTile);
  hull_.resize(static_cast<size_t>(longest) + 1);

  // Voxels outside the window are treated as not-obstacle, and they are no free space either:
  // the transforms see only the window. An obstacle just beyond it is missed (distances near
  // the border may be too large), and an obstacle cut by the border is as deep as its part
  // inside. The planner's window covers the trajectory plus max_distance so that this does
  // not matter.
  size_t obstacles = 0;
  size_t i = 0;
  Eigen::Vector3i key;
  for (int z = 0; z < grid_.dims.z(); ++z)
    for (int y = 0; y < grid_.dims.y(); ++y)
      for (int x = 0; x < grid_.dims.x(); ++x, ++i) {
        key = key0 + Eigen::Vector3i(x, y, z);
        const VoxelState s = map.voxel_state(key);
        const bool obstacle = s == VoxelState::occupied || (options.unknown_is_occupied && s == VoxelState::unknown);
        obstacle_[i] = obstacle ? kObstacle : 0;
        obstacles += obstacle ? 1 : 0;
      }

  const float cap = static_cast<float>(options.max_distance);
  if (obstacles == 0 || obstacles == size) {  // one half is empty: everything at the cap
    std::fill(values_.begin(), values_.end(), obstacles == 0 ? cap : -cap);
    return;
  }
  const size_t interior = mark_boundary();
  // Squared voxel distances above `keep` end at the cap (a voxel of margin against rounding).
  const double cap_voxels = options.max_distance * inv_resolution_;
  const auto keep = static_cast<std::int32_t>(
      std::min(std::ceil(cap_voxels * cap_voxels) + 1.0, 3.0 * kMaxAxisVoxels * kMaxAxisVoxels));
  const int cap_radius = static_cast<int>(std::min(std::ceil(cap_voxels) + 1.0, 2.0 * kMaxAxisVoxels));
  // Metres from squared voxel distances: looked up for the usual caps (a square root per voxel
  // was a tenth of the time), computed otherwise. kFar (nothing within the cap) gives the cap.
  const bool lookup = keep < kMaxRootTable;
  if (lookup && (root_keep_ != keep || root_resolution_ != res || root_cap_ != cap)) {
    roots_.resize(static_cast<size_t>(keep) + 2);
    for (std::int32_t k = 0; k <= keep; ++k)
      roots_[static_cast<size_t>(k)] = std::min(static_cast<float>(std::sqrt(static_cast<double>(k)) * res), cap);
    roots_[static_cast<size_t>(keep) + 1] = cap;
    root_keep_ = keep;
    root_resolution_ = res;
    root_cap_ = cap;
  }
  auto metres = [&](std::int32_t sq) {
    return lookup ? roots_[static_cast<size_t>(std::min(sq, keep + 1))]
                  : std::min(static_cast<float>(std::sqrt(static_cast<double>(sq)) * res), cap);
  };
  // The positive half: to the obstacles, over the whole window.
  squared_distances(kObstacle | kBoundary, keep, Eigen::Vector3i::Zero(), grid_.dims);
  for (i = 0; i < size; ++i)
    if (!(obstacle_[i] & kObstacle)) values_[i] = metres(sq_[i]);
  // The negative half: obstacle voxels on a surface are one voxel deep; only the interior ones
  // need the transform, and only over their bounding box grown by the deepest one's depth
  // (their nearest free voxels lie within it). Obstacles seen by a depth camera are thin
  // shells, so this is usually a small box or nothing; with unknown_is_occupied it is not.
  const float one_voxel = std::min(static_cast<float>(res), cap);
  for (i = 0; i < size; ++i)
    if (obstacle_[i] == (kObstacle | kBoundary)) values_[i] = -one_voxel;
  if (interior == 0) return;
  Eigen::Vector3i box_lo, box_hi;
  const int depth = interior_depth_bound(interior, cap_radius, box_lo, box_hi);
  const std::int32_t keep_inside = depth < 0 ? keep : std::min(keep, depth * depth);
  const int grow = depth < 0 ? cap_radius : depth;
  box_lo = (box_lo.array() - grow).max(0).matrix();
  box_hi = (box_hi.array() + grow).min(grid_.dims.array() - 1).matrix();
  squared_distances(kBoundary, keep_inside, box_lo, box_hi - box_lo + Eigen::Vector3i::Ones());
  for (i = 0; i < size; ++i)
    if (obstacle_[i] == kObstacle)
      values_[i] = -metres(sq_[i]);
}

double Esdf::distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const {
  if (values_.empty()) throw Error("Esdf::distance: called before compute()");
  if (!p.allFinite()) {
    if (gradient) gradient->setConstant(std::numeric_limits<double>::quiet_NaN());
    return std::numeric_limits<double>::quiet_NaN();
  }
  // Continuous cell coordinates with the voxel centres at the integers, clamped to the window's
  // centres; `step` is the offset of the upper neighbour, 0 where clamped (a flat extension).
  const size_t strides[3] = {1, static_cast<size_t>(grid_.dims.x()),
                             static_cast<size_t>(grid_.dims.x()) * static_cast<size_t>(grid_.dims.y())};
  size_t base = 0, step[3];
  double t[3];
  for (int a = 0; a < 3; ++a) {
    const int n = grid_.dims[a];
    const double u = (p[a] - grid_.origin[a]) * inv_resolution_ - 0.5;
    int c;
    if (u <= 0.0 || n == 1) {
      c = 0;
      t[a] = 0.0;
      step[a] = 0;
    } else if (u >= n - 1) {
      c = n - 1;
      t[a] = 0.0;
      step[a] = 0;
    } else {
      c = std::min(static_cast<int>(u), n - 2);
      t[a] = u - c;
      step[a] = strides[a];
    }
    base += static_cast<size_t>(c) * strides[a];
  }
  const float* v = values_.data() + base;
  const size_t sx = step[0], sy = step[1], sz = step[2];
  const double c000 = v[0], c100 = v[sx], c010 = v[sy], c110 = v[sx + sy];
  const double c001 = v[sz], c101 = v[sx + sz], c011 = v[sy + sz], c111 = v[sx + sy + sz];
  const double tx = t[0], ty = t[1], tz = t[2];
  // Along x first, then y, then z.
  const double c00 = c000 + (c100 - c000) * tx, c10 = c010 + (c110 - c010) * tx;
  const double c01 = c001 + (c101 - c001) * tx, c11 = c011 + (c111 - c011) * tx;
  const double c0 = c00 + (c10 - c00) * ty, c1 = c01 + (c11 - c01) * ty;
  if (gradient) {
    // A clamped axis has step 0, so its differences (and gradient component) vanish.
    const double dx0 = (c100 - c000) + ((c110 - c010) - (c100 - c000)) * ty;
    const double dx1 = (c101 - c001) + ((c111 - c011) - (c101 - c001)) * ty;
    (*gradient)[0] = (dx0 + (dx1 - dx0) * tz) * inv_resolution_;
    (*gradient)[1] = ((c10 - c00) + ((c11 - c01) - (c10 - c00)) * tz) * inv_resolution_;
    (*gradient)[2] = (c1 - c0) * inv_resolution_;
  }
  return c0 + (c1 - c0) * tz;
}

double Esdf::voxel_distance(const Eigen::Vector3i& cell) const {
  if (!grid_.contains(cell) || values_.empty()) {
    std::ostringstream s;
    s << "Esdf::voxel_distance: cell (" << cell.x() << ", " << cell.y() << ", " << cell.z()
      << ") is outside the grid of " << grid_.dims.x() << " x " << grid_.dims.y() << " x " << grid_.dims.z()
      << " voxels";
    throw Error(s.str());
  }
  return values_[grid_.index(cell)];
}

Eigen::AlignedBox3d Esdf::bounds() const {
  return Eigen::AlignedBox3d(grid_.origin, grid_.origin + grid_.dims.cast<double>() * grid_.resolution);
}

}  // namespace qnav

#include "core/codec/lattice_plane.h"

#include <algorithm>
#include <bit>
#include <cstdlib>

namespace pcm::codec {

namespace {

// count² × the covariance, exact: count Σ d dᵀ - (Σ d)(Σ d)ᵀ over the offsets d from the first
// point, each shifted right (rounding down) until the largest fits 15 bits, so that every product
// below fits 64 bits. Six entries: xx yy zz xy xz yz.
struct Scatter {
  int64_t xx, yy, zz, xy, xz, yz;
};

Scatter ScatterOf(std::span<const GridPoint> points) {
  int64_t largest = 0;
  for (const GridPoint& p : points) {
    for (int a = 0; a < 3; ++a) largest = std::max(largest, std::abs(p[a] - points[0][a]));
  }
  const int shift =
      std::max(0, static_cast<int>(std::bit_width(static_cast<uint64_t>(largest))) - 15);
  int64_t sum[3] = {0, 0, 0}, products[6] = {0, 0, 0, 0, 0, 0};
  for (const GridPoint& p : points) {
    int64_t d[3];
    for (int a = 0; a < 3; ++a) {
      d[a] = (p[a] - points[0][a]) >> shift;
      sum[a] += d[a];
    }
    products[0] += d[0] * d[0];
    products[1] += d[1] * d[1];
    products[2] += d[2] * d[2];
    products[3] += d[0] * d[1];
    products[4] += d[0] * d[2];
    products[5] += d[1] * d[2];
  }
  const int64_t n = static_cast<int64_t>(points.size());
  return {n * products[0] - sum[0] * sum[0], n * products[1] - sum[1] * sum[1],
          n * products[2] - sum[2] * sum[2], n * products[3] - sum[0] * sum[1],
          n * products[4] - sum[0] * sum[2], n * products[5] - sum[1] * sum[2]};
}

// A direction with its spread and squared length.
struct Candidate {
  LatticeVector v;
  int64_t spread, norm2;
  // Whether this spreads the points less than `other`, per unit length (exact; ties keep other).
  bool FlatterThan(const Candidate& other) const {
    return spread * other.norm2 < other.spread * norm2;
  }
};

// The flattest of the 13 directions with components in {-1, 0, 1} (one of each ± pair; ties keep
// the first), times 8, so that the unit moves after are steps of about 7°. The spread along v is
// vᵀ S v, S the scatter: written out here for each direction.
Candidate FlattestStart(const Scatter& s) {
  const int64_t xy = 2 * s.xy, xz = 2 * s.xz, yz = 2 * s.yz;
  const int64_t diagonal = s.xx + s.yy + s.zz;
  const std::array<Candidate, 13> units = {{
      {{1, 0, 0}, s.xx, 1},
      {{0, 1, 0}, s.yy, 1},
      {{0, 0, 1}, s.zz, 1},
      {{1, 1, 0}, s.xx + s.yy + xy, 2},
      {{1, -1, 0}, s.xx + s.yy - xy, 2},
      {{1, 0, 1}, s.xx + s.zz + xz, 2},
      {{1, 0, -1}, s.xx + s.zz - xz, 2},
      {{0, 1, 1}, s.yy + s.zz + yz, 2},
      {{0, 1, -1}, s.yy + s.zz - yz, 2},
      {{1, 1, 1}, diagonal + xy + xz + yz, 3},
      {{1, 1, -1}, diagonal + xy - xz - yz, 3},
      {{1, -1, 1}, diagonal - xy + xz - yz, 3},
      {{1, -1, -1}, diagonal - xy - xz + yz, 3},
  }};
  Candidate best = units[0];
  for (const Candidate& candidate : units) {
    if (candidate.FlatterThan(best)) best = candidate;
  }
  constexpr int64_t kLength = 8;
  for (int a = 0; a < 3; ++a) best.v[a] *= kLength;
  best.spread *= kLength * kLength;
  best.norm2 *= kLength * kLength;
  return best;
}

// The flattest of the six unit moves from `from` (or `from` itself). The spread along v + t e_a
// is that along v plus 2 t (S v)_a + S_aa: exact, and without multiplying the scatter out again.
Candidate FlattestMove(const Scatter& s, const Candidate& from) {
  const LatticeVector& v = from.v;
  const int64_t scattered[3] = {s.xx * v[0] + s.xy * v[1] + s.xz * v[2],
                                s.xy * v[0] + s.yy * v[1] + s.yz * v[2],
                                s.xz * v[0] + s.yz * v[1] + s.zz * v[2]};
  const int64_t diagonal[3] = {s.xx, s.yy, s.zz};
  Candidate moved = from;
  for (int axis = 0; axis < 3; ++axis) {
    for (int64_t step : {-1, 1}) {
      const int64_t norm2 = from.norm2 + 2 * step * v[axis] + 1;
      if (norm2 == 0) continue;
      Candidate candidate{v, from.spread + 2 * step * scattered[axis] + diagonal[axis], norm2};
      candidate.v[axis] += step;
      if (candidate.FlatterThan(moved)) moved = candidate;
    }
  }
  return moved;
}

}  // namespace

LatticePlane FitLatticePlane(std::span<const GridPoint> points) {
  const Scatter s = ScatterOf(points);
  Candidate best = FlattestStart(s);
  for (int round = 0; round < 8; ++round) {
    const Candidate moved = FlattestMove(s, best);
    if (moved.v == best.v) break;
    best = moved;
  }
  LatticePlane plane;
  plane.normal = best.v;
  plane.count = static_cast<int64_t>(points.size());
  for (const GridPoint& p : points) {
    for (int a = 0; a < 3; ++a) plane.twice_sum[a] += 2 * p[a];
  }
  return plane;
}

}  // namespace pcm::codec

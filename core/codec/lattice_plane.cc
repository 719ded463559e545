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

int64_t Spread(const Scatter& s, const LatticeVector& v) {
  return s.xx * v[0] * v[0] + s.yy * v[1] * v[1] + s.zz * v[2] * v[2] +
         2 * (s.xy * v[0] * v[1] + s.xz * v[0] * v[2] + s.yz * v[1] * v[2]);
}

int64_t Norm2(const LatticeVector& v) { return v[0] * v[0] + v[1] * v[1] + v[2] * v[2]; }

// A direction with its spread and squared length, worked out once.
struct Candidate {
  LatticeVector v;
  int64_t spread, norm2;
  Candidate(const Scatter& s, const LatticeVector& direction)
      : v(direction), spread(Spread(s, direction)), norm2(Norm2(direction)) {}
  // Whether this spreads the points less than `other`, per unit length (exact; ties keep other).
  bool FlatterThan(const Candidate& other) const {
    return spread * other.norm2 < other.spread * norm2;
  }
};

// The 13 directions with components in {-1, 0, 1}, one of each ± pair, times 8 (so that the
// unit moves after are steps of about 7°).
constexpr std::array<LatticeVector, 13> kStarts = {{{8, 0, 0},
                                                    {0, 8, 0},
                                                    {0, 0, 8},
                                                    {8, 8, 0},
                                                    {8, -8, 0},
                                                    {8, 0, 8},
                                                    {8, 0, -8},
                                                    {0, 8, 8},
                                                    {0, 8, -8},
                                                    {8, 8, 8},
                                                    {8, 8, -8},
                                                    {8, -8, 8},
                                                    {8, -8, -8}}};

}  // namespace

LatticePlane FitLatticePlane(std::span<const GridPoint> points) {
  const Scatter s = ScatterOf(points);
  Candidate best(s, kStarts[0]);
  for (size_t k = 1; k < kStarts.size(); ++k) {
    const Candidate candidate(s, kStarts[k]);
    if (candidate.FlatterThan(best)) best = candidate;
  }
  for (int round = 0; round < 8; ++round) {
    Candidate moved = best;
    for (int axis = 0; axis < 3; ++axis) {
      for (int step : {-1, 1}) {
        LatticeVector direction = best.v;
        direction[axis] += step;
        if (Norm2(direction) == 0) continue;
        const Candidate candidate(s, direction);
        if (candidate.FlatterThan(moved)) moved = candidate;
      }
    }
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

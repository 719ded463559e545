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

// Whether a spreads the points less than b, per unit length (exact; ties keep b).
bool Flatter(const Scatter& s, const LatticeVector& a, const LatticeVector& b) {
  return Spread(s, a) * Norm2(b) < Spread(s, b) * Norm2(a);
}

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
  LatticeVector best = kStarts[0];
  for (size_t k = 1; k < kStarts.size(); ++k) {
    if (Flatter(s, kStarts[k], best)) best = kStarts[k];
  }
  for (int round = 0; round < 8; ++round) {
    LatticeVector moved = best;
    for (int axis = 0; axis < 3; ++axis) {
      for (int step : {-1, 1}) {
        LatticeVector candidate = best;
        candidate[axis] += step;
        if (Norm2(candidate) > 0 && Flatter(s, candidate, moved)) moved = candidate;
      }
    }
    if (moved == best) break;
    best = moved;
  }
  LatticePlane plane;
  plane.normal = best;
  plane.count = static_cast<int64_t>(points.size());
  for (const GridPoint& p : points) {
    for (int a = 0; a < 3; ++a) plane.twice_sum[a] += 2 * p[a];
  }
  return plane;
}

}  // namespace pcm::codec

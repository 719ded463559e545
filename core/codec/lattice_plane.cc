#include "core/codec/lattice_plane.h"

namespace pcm::codec {

namespace {

// count² × the covariance, exact: count Σ p pᵀ - (Σ p)(Σ p)ᵀ, over offsets from the first point.
struct Scatter {
  __int128 m[3][3];
};

Scatter ScatterOf(std::span<const GridPoint> points) {
  int64_t sum[3] = {0, 0, 0};
  int64_t products[3][3] = {};
  const GridPoint& base = points[0];
  for (const GridPoint& p : points) {
    const int64_t d[3] = {p[0] - base[0], p[1] - base[1], p[2] - base[2]};
    for (int i = 0; i < 3; ++i) {
      sum[i] += d[i];
      for (int j = 0; j < 3; ++j) products[i][j] += d[i] * d[j];
    }
  }
  const int64_t n = static_cast<int64_t>(points.size());
  Scatter s;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      s.m[i][j] = __int128{n} * products[i][j] - __int128{sum[i]} * sum[j];
    }
  }
  return s;
}

__int128 Spread(const Scatter& s, const LatticeVector& v) {
  __int128 total = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) total += s.m[i][j] * v[i] * v[j];
  }
  return total;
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

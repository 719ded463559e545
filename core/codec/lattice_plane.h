// Private to core/codec: the plane through a few points of the grid, found in integers only, so
// that any decoder finds exactly the encoder's plane (docs/pcmz-format.md, "Lattice planes").
// Its normal is a small integer vector: of the 13 axis and diagonal directions (times 8), the one
// with the least spread of the points along it (n^T C n / n^T n, compared by cross-
// multiplication), then moved by one along an axis while that lowers the spread, at most eight
// times.
#pragma once

#include <array>
#include <cstdint>
#include <span>

namespace pcm::codec {

using GridPoint = std::array<int64_t, 3>;
using LatticeVector = std::array<int64_t, 3>;

struct LatticePlane {
  LatticeVector normal{};  // not zero; components within ±16
  GridPoint twice_sum{};   // 2 × the sum of the points: the plane holds their mean
  int64_t count = 0;       // the points fitted
  // count × 2 × the signed distance of `twice_point` / 2 from the plane, times |normal|.
  int64_t ScaledDistance(const GridPoint& twice_point) const {
    int64_t d = 0;
    for (int a = 0; a < 3; ++a) d += (count * twice_point[a] - twice_sum[a]) * normal[a];
    return d;
  }
};

// The plane through `points` (at least 3; coordinates within ±2^24 of each other; up to 17).
LatticePlane FitLatticePlane(std::span<const GridPoint> points);

}  // namespace pcm::codec

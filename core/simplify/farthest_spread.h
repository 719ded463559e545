// The farthest-point spread a flat-grid cell keeps its points by (core/simplify/flat_grid.h).
// Private to core/simplify.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/geometry/point_batch.h"

namespace pcm::simplify_internal {

// Picks `kept - 1` points of a cell beyond the one it keeps first: each the point farthest from
// those picked so far (ties: the lowest position). `position_of(j)` gives point j of the cell's
// `group_size`, in point order; `first` is the position of the point kept first. Appends the
// positions picked to `out`, never `first` nor one twice (REQUIRES: kept <= group_size).
//
// Once every point left lies on a picked one (duplicate points, the commonest defect of real
// scans), the rest are taken in point order without measuring again: linear in the cell's
// points then, where measuring every pick is quadratic.
template <typename PositionOf>
void FarthestPointSpread(size_t group_size, PositionOf position_of, size_t first, uint32_t kept,
                         std::vector<float>& distance, std::vector<size_t>& out) {
  constexpr float kTaken = -1;
  distance.assign(group_size, std::numeric_limits<float>::infinity());
  distance[first] = kTaken;
  size_t last = first;
  for (uint32_t k = 1; k < kept; ++k) {
    const Vec3f from = position_of(last);
    size_t best = first;  // taken: any point left is farther
    for (size_t j = 0; j < group_size; ++j) {
      if (distance[j] == kTaken) continue;
      distance[j] = std::min(distance[j], (position_of(j) - from).squaredNorm());
      if (distance[j] > distance[best]) best = j;
    }
    if (distance[best] == 0) {
      for (size_t j = 0; j < group_size && k < kept; ++j) {
        if (distance[j] != kTaken) {
          out.push_back(j);
          ++k;
        }
      }
      return;
    }
    last = best;
    distance[best] = kTaken;
    out.push_back(best);
  }
}

}  // namespace pcm::simplify_internal

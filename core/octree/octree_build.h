// Internal to pcm_octree: the leaf construction behind Octree::Build, and the quantisation it
// shares with Cube::CellOf.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/geometry/point_batch.h"
#include "core/octree/octree.h"

namespace pcm::octree_internal {

// One axis of Cube::CellOf: floor((p - min) * scale) clamped into [0, max_cell], where scale is
// 2^level / side and max_cell 2^level - 1. Every octant decision goes through here so that the
// tree and CellOf agree exactly. Branch-free; NaN maps to 0.
inline uint32_t QuantizeAxis(float p, double min, double scale, double max_cell) {
  const double s = (static_cast<double>(p) - min) * scale;
  // std::max(0, NaN) is 0. Truncation is floor on [0, max_cell].
  return static_cast<uint32_t>(std::min(std::max(0.0, s), max_cell));
}

// The leaves of Octree::BuildSubtree under `start`, in Morton order, each leaf's points in the
// canonical order; reorders `points` in place.
std::vector<Leaf> BuildLeaves(PointBatch& points, const Cube& root, NodeKey start,
                              const OctreeOptions& options);

}  // namespace pcm::octree_internal

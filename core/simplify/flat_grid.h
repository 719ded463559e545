// The points flat regions keep: one original point per occupied cell of a uniform grid, with
// the cell size searched so that the cells number the flat budget. At rates below one point a
// leaf, per-leaf rounding leaves holes wherever neighbouring leaves all round down; a grid
// spaces the kept points as evenly as a voxel grid does (ALGORITHMS.md §3: "flat leaves are
// merged with flat neighbours"), while keeping original points rather than centroids.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/geometry/point_batch.h"
#include "core/octree/octree.h"

namespace pcm {

// Indices of `count` points among the points of the leaves with a nonzero `density` (1, 2 or 3:
// a leaf of density d is sampled on cells of side s / sqrt(d), so it keeps about d times as many
// points per area; thesis §4.4.3). Each occupied cell keeps the point nearest the centre of its
// points' bounding box (which bounds the distance to the cell's farthest point better than the
// mean does); the cell side s is searched so that the cell count comes within 0.5 % below
// `count`, and the remaining points go to the cells holding most points per kept point, each
// the point farthest from those the cell keeps. All points when `count` reaches their number.
// Sorted ascending; deterministic. Memory: about 60 bytes a kept point.
// REQUIRES: density.size() == leaves.size(), density values in [0, 3].
std::vector<uint32_t> SelectOnGrid(std::span<const Vec3f> positions, std::span<const Leaf> leaves,
                                   std::span<const uint8_t> density, const Cube& root,
                                   uint64_t count);

}  // namespace pcm

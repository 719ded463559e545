// Internal to pcm_octree: the leaf construction behind Octree::Build.
#pragma once

#include <cstdint>
#include <vector>

#include "core/geometry/point_batch.h"
#include "core/octree/octree.h"

namespace pcm::octree_internal {

// The leaves of Octree::BuildSubtree under `start`, in Morton order, each leaf's points in the
// canonical order; reorders `points` in place.
std::vector<Leaf> BuildLeaves(PointBatch& points, const Cube& root, NodeKey start,
                              const OctreeOptions& options);

}  // namespace pcm::octree_internal

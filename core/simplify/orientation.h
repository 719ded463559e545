// Consistent normal orientation over the leaves (ALGORITHMS.md §3, thesis §4.4.7): each
// connected part starts at its highest leaf, whose normal is made to point to +z, and the
// orientation spreads to neighbouring leaves, most reliable link first (as Hoppe's MST does).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/geometry/point_batch.h"
#include "core/octree/octree.h"

namespace pcm {

// What orientation reads of each leaf, one entry a leaf.
struct LeafFrames {
  std::span<const Vec3f> normals;  // unit, either sign
  std::span<const Vec3f> centroids;
  std::span<const float> top_z;  // the largest z of the leaf's points
};

// +1 or -1 per leaf: multiply a leaf's normal by it to orient it. The link between two adjacent
// leaves (Octree::Adjacent) is trusted by how parallel their normals are and how tangent the step
// between their centroids is, so orientation does not jump across a thin sheet to its other side.
// Deterministic; O(leaves + links).
std::vector<int8_t> OrientLeaves(const LeafFrames& frames, const Octree& octree);

}  // namespace pcm

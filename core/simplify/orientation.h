// Consistent normal orientation over the leaves (ALGORITHMS.md §3, thesis §4.4.7): each
// connected part starts at its highest leaf, whose normal is made to point to +z, and the
// orientation spreads to neighbouring leaves, most reliable link first (as Hoppe's MST does).
#pragma once

#include <algorithm>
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

// Orientation runs in two levels, so that its first and costly one is parallel: each block of
// consecutive leaves (a compact region, leaves being in Morton order) is oriented on its own,
// part by part; then the parts are oriented against one another over the links between blocks.
// The link between two adjacent leaves (Octree::Adjacent) is trusted by how parallel their
// normals are and how tangent the step between their centroids is, so orientation does not jump
// across a thin sheet to its other side. Deterministic; O(leaves + links).
//
// The caller supplies each block's adjacency (Octree::AdjacentRange), which it computes anyway:
// OrientBlock each block (in any order, in parallel) once its leaves' normals are final, then
// Finish once all are.
class LeafOrienter {
 public:
  static constexpr uint32_t kBlockLeaves = 4096;

  // Reads `frames` in OrientBlock (the block's leaves) and in Finish (all leaves).
  explicit LeafOrienter(const LeafFrames& frames);

  uint32_t blocks() const { return static_cast<uint32_t>(block_parts_.size()); }
  uint32_t BlockBegin(uint32_t block) const { return block * kBlockLeaves; }
  uint32_t BlockEnd(uint32_t block) const { return std::min(leaves_, BlockBegin(block + 1)); }

  // Level 1 for one block: `rows` holds the adjacency of exactly the block's leaves.
  // Thread-safe for distinct blocks.
  void OrientBlock(uint32_t block, const AdjacencyRows& rows);
  // Level 2, after every block: +1 or -1 per leaf; multiply a leaf's normal by it to orient it.
  std::vector<int8_t> Finish();

 private:
  // A link between leaves of different blocks, a < b.
  struct CrossLink {
    uint32_t a = 0;
    uint32_t b = 0;
  };

  LeafFrames frames_;
  uint32_t leaves_ = 0;
  std::vector<int8_t> sign_;
  std::vector<uint32_t> part_;                      // index into the leaf's block's parts
  std::vector<std::vector<uint32_t>> block_parts_;  // each part's seed, its highest leaf
  std::vector<std::vector<CrossLink>> block_links_;
};

}  // namespace pcm

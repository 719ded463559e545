// Consistent normal orientation over the leaves (docs/algorithms.md §3, thesis §4.4.7): each
// connected part starts at its highest leaf, whose normal is made to point to +z, and the
// orientation spreads to neighbouring leaves, most reliable link first (as Hoppe's MST does).
//
// It runs in two levels, so that the first and costly one is parallel and local to a tile of the
// tiled engine. Level 1 orients each block (a compact node of the octree, OrientationBlocks) on its
// own, part by part, and records the links leaving the block. Level 2 (OrientParts) orients the
// parts against one another over those links, once every block's are known. A link between two
// adjacent leaves (Octree::Adjacent) is trusted by how parallel their normals are and how tangent
// the step between their centroids is, so orientation does not jump across a thin sheet to its
// other side. Deterministic; O(leaves + links).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/geometry/point_batch.h"
#include "core/octree/octree.h"

namespace pcm {

// Blocks hold at most this many points (unless one leaf holds more). A tile of the tiled engine
// holds at least as many, so blocks never straddle tiles: a tile's blocks are the whole cloud's.
inline constexpr uint64_t kOrientationBlockPoints = 4096;

// The blocks among `leaves`, which are the leaves of node `start` in Morton order: the coarsest
// nodes inside `start` holding at most kOrientationBlockPoints points, as boundaries into
// `leaves` plus `first`: block b is [result[b], result[b + 1]). A leaf is never cut.
std::vector<uint32_t> OrientationBlocks(std::span<const Leaf> leaves, NodeKey start,
                                        uint32_t first = 0);

// What orientation reads of each leaf, one entry a leaf (indexed as the tree's leaves).
struct LeafFrames {
  std::span<const Vec3f> normals;  // unit, either sign
  std::span<const Vec3f> centroids;
  std::span<const float> top_z;  // the largest z of the leaf's points
};

// A link leaving its block: leaves a < b, a in the block that found it.
struct BlockLink {
  uint32_t a = 0;
  uint32_t b = 0;
};

// Level 1's result for consecutive blocks (a tile's, or the whole cloud's).
struct BlockOrientation {
  uint32_t first_leaf = 0;          // the leaves [first_leaf, first_leaf + sign.size())
  std::vector<int8_t> sign;         // per leaf: +1 or -1 within its part
  std::vector<uint32_t> part;       // per leaf: its part, numbered over these blocks
  std::vector<uint32_t> part_seed;  // per part: its seed, the part's highest leaf
  std::vector<BlockLink> links;     // block by block, each in the order found
};

// Level 1 over the blocks [block_begin[0], block_begin.back()) of leaves.
class LeafOrienter {
 public:
  // Reads `frames` in OrientBlock. REQUIRES: block_begin ascending, at least one entry.
  LeafOrienter(const LeafFrames& frames, std::vector<uint32_t> block_begin);

  uint32_t blocks() const { return static_cast<uint32_t>(block_begin_.size() - 1); }
  uint32_t BlockBegin(uint32_t block) const { return block_begin_[block]; }
  uint32_t BlockEnd(uint32_t block) const { return block_begin_[block + 1]; }

  // Orients one block; `rows` holds the adjacency of at least the block's leaves. Thread-safe
  // for distinct blocks.
  void OrientBlock(uint32_t block, const AdjacencyRows& rows);
  // After every block.
  BlockOrientation Take() &&;

 private:
  LeafFrames frames_;
  std::vector<uint32_t> block_begin_;
  std::vector<int8_t> sign_;
  std::vector<uint32_t> part_;                      // index into the leaf's block's parts
  std::vector<std::vector<uint32_t>> block_parts_;  // each part's seed
  std::vector<std::vector<BlockLink>> block_links_;
};

// A link between two parts, scored: how far it is trusted and how b's orientation follows a's.
struct PartLink {
  uint32_t a = 0;
  uint32_t b = 0;
  int8_t bucket = 0;
  int8_t relation = 1;
};

// One end of a link: the leaf's normal (as level 1 read it), centroid and level-1 sign.
struct LinkEnd {
  Vec3f normal;
  Vec3f centroid;
  int8_t sign = 1;
};
// The scored link from part `a_part` (end `a`) to part `b_part` (end `b`).
PartLink ScoreLink(uint32_t a_part, const LinkEnd& a, uint32_t b_part, const LinkEnd& b);

// The links OrientParts needs of `links`: for each pair of parts, the first link of the highest
// bucket, where it was; the others never change a flip (a part follows its best link, the first
// among equals). Links with a negative bucket (not yet scored) all stay, in order.
std::vector<PartLink> StrongestLinks(std::span<const PartLink> links);

// Level 2: +1 or -1 per part (multiply its leaves' level-1 signs by it). `part_top_z` is each
// part's seed's top z, parts in the order of the blocks; `links` as the blocks found them.
std::vector<int8_t> OrientParts(std::span<const float> part_top_z, std::span<const PartLink> links);

}  // namespace pcm

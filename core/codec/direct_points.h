// Private to core/codec: the remaining bits of the points the octree codes directly (isolated
// points, geometry_coder.cc), coded once the octree is done, in Morton order. Each one's cell is
// split level by level; the children are ranked by their distance to the plane through the
// points decoded just before it (when they are near enough to fix one), and the true child's rank
// is coded: a point on a surface sits in one of the children that the surface crosses, so the
// first ranks take most of the probability where 3 bits a level would be spent without it.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/codec/range_coder.h"

namespace pcm::codec {

struct DirectCell {
  uint64_t code = 0;    // the cell's code at its level
  int levels_left = 0;  // octree levels under it, to be coded (>= 1)
  // The code of its voxel at the full depth, with its levels still to come as zeros.
  uint64_t corner() const { return code << (3 * levels_left); }
};

// Codes the voxel codes `voxels` of `cells`. REQUIRES: cells sorted by corner(), each voxel
// inside its cell.
void EncodeDirectPoints(std::span<const DirectCell> cells, std::span<const uint64_t> voxels,
                        RangeEncoder& coder);

// The voxel codes of `cells` (sorted by corner()), as EncodeDirectPoints wrote them.
std::vector<uint64_t> DecodeDirectPoints(std::span<const DirectCell> cells, RangeDecoder& coder);

}  // namespace pcm::codec

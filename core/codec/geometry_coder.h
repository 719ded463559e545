// The positions of a .pcmz block, lossless on its grid: an octree over the block's cube, coded
// level by level as one occupancy byte a node, each child's bit under a context of the node's
// face neighbours (as MPEG G-PCC's neighbour-dependent contexts), then the count of points a
// voxel where more than one point falls in it (docs/pcmz-format.md, "Geometry").
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/base/status.h"
#include "core/codec/range_coder.h"

namespace pcm::codec {

// Codes `codes`, the Morton codes (core/codec/morton.h) of the block's points in a cube of side
// 2^depth, into `coder`. REQUIRES: codes sorted ascending (equal codes adjacent), not empty, all
// below 2^(3 depth), depth <= kMaxDepth.
void EncodeGeometry(std::span<const uint64_t> codes, int depth, RangeEncoder& coder);

// Decodes what EncodeGeometry wrote for exactly `point_count` points: their Morton codes,
// ascending. Work and memory are bounded by point_count whatever the bytes say; a stream that
// describes more or fewer points, or runs past its bytes, is INVALID_ARGUMENT naming what.
Result<std::vector<uint64_t>> DecodeGeometry(RangeDecoder& coder, int depth, uint32_t point_count);

}  // namespace pcm::codec

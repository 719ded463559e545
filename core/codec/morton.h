// Morton codes of block-local grid coordinates, up to 21 bits an axis: the order a .pcmz block
// stores its points in. Within each 3-bit group, x is the high bit and z the low one.
#pragma once

#include <cstdint>

#include "core/octree/node_key.h"

namespace pcm::codec {

inline constexpr int kMaxDepth = kMaxOctreeDepth;  // bits an axis: 63 bits of code

inline uint64_t MortonCode(uint32_t x, uint32_t y, uint32_t z) {
  return (MortonSpread3(x) << 2) | (MortonSpread3(y) << 1) | MortonSpread3(z);
}
inline uint32_t MortonX(uint64_t code) { return MortonCompact3(code >> 2); }
inline uint32_t MortonY(uint64_t code) { return MortonCompact3(code >> 1); }
inline uint32_t MortonZ(uint64_t code) { return MortonCompact3(code); }

}  // namespace pcm::codec

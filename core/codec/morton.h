// Morton codes of block-local grid coordinates, up to 21 bits an axis: the order a .pcmz block
// stores its points in. Within each 3-bit group, x is the high bit and z the low one.
#pragma once

#include <cstdint>

namespace pcm::codec {

inline constexpr int kMaxDepth = 21;  // bits an axis: 63 bits of code

// Spreads the low 21 bits of v to every third bit.
inline uint64_t Spread3(uint64_t v) {
  v &= 0x1FFFFF;
  v = (v | (v << 32)) & 0x1F00000000FFFFull;
  v = (v | (v << 16)) & 0x1F0000FF0000FFull;
  v = (v | (v << 8)) & 0x100F00F00F00F00Full;
  v = (v | (v << 4)) & 0x10C30C30C30C30C3ull;
  v = (v | (v << 2)) & 0x1249249249249249ull;
  return v;
}

// The inverse of Spread3.
inline uint32_t Compact3(uint64_t v) {
  v &= 0x1249249249249249ull;
  v = (v ^ (v >> 2)) & 0x10C30C30C30C30C3ull;
  v = (v ^ (v >> 4)) & 0x100F00F00F00F00Full;
  v = (v ^ (v >> 8)) & 0x1F0000FF0000FFull;
  v = (v ^ (v >> 16)) & 0x1F00000000FFFFull;
  v = (v ^ (v >> 32)) & 0x1FFFFF;
  return static_cast<uint32_t>(v);
}

inline uint64_t MortonCode(uint32_t x, uint32_t y, uint32_t z) {
  return (Spread3(x) << 2) | (Spread3(y) << 1) | Spread3(z);
}
inline uint32_t MortonX(uint64_t code) { return Compact3(code >> 2); }
inline uint32_t MortonY(uint64_t code) { return Compact3(code >> 1); }
inline uint32_t MortonZ(uint64_t code) { return Compact3(code); }

}  // namespace pcm::codec

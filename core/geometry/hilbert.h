// The 3-D Hilbert curve index of an integer cell: neighbours along the curve are neighbours in
// space, with no jumps (unlike Morton order), which makes it the right order for spreading
// rounding errors evenly over a surface.
#pragma once

#include <cstdint>

namespace pcm {

// REQUIRES: x, y, z < 2^bits, bits <= 21. Skilling's transpose algorithm (AIP Conf. Proc. 707,
// 2004), O(bits).
uint64_t HilbertIndex(uint32_t x, uint32_t y, uint32_t z, int bits);

}  // namespace pcm

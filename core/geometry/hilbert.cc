#include "core/geometry/hilbert.h"

#include <utility>

namespace pcm {

uint64_t HilbertIndex(uint32_t x, uint32_t y, uint32_t z, int bits) {
  uint32_t v[3] = {x, y, z};
  const uint32_t top = uint32_t{1} << (bits - 1);
  // Inverse undo of excess work: axes to transposed Hilbert form.
  for (uint32_t q = top; q > 1; q >>= 1) {
    const uint32_t p = q - 1;
    for (int i = 0; i < 3; ++i) {
      if (v[i] & q) {
        v[0] ^= p;
      } else {
        const uint32_t t = (v[0] ^ v[i]) & p;
        v[0] ^= t;
        v[i] ^= t;
      }
    }
  }
  // Gray encode.
  for (int i = 1; i < 3; ++i) v[i] ^= v[i - 1];
  uint32_t t = 0;
  for (uint32_t q = top; q > 1; q >>= 1) {
    if (v[2] & q) t ^= q - 1;
  }
  for (uint32_t& c : v) c ^= t;
  // Interleave the transposed bits, most significant first.
  uint64_t index = 0;
  for (int b = bits - 1; b >= 0; --b) {
    for (int i = 0; i < 3; ++i) index = (index << 1) | ((v[i] >> b) & 1);
  }
  return index;
}

}  // namespace pcm

#include "core/octree/node_key.h"

namespace pcm {
NodeKey NodeKey::FromCell(int level, Cell cell) {
  assert(level >= 0 && level <= kMaxOctreeDepth);
  assert(cell.x < (uint64_t{1} << level) && cell.y < (uint64_t{1} << level) &&
         cell.z < (uint64_t{1} << level));
  const uint64_t path =
      MortonSpread3(cell.x) << 2 | MortonSpread3(cell.y) << 1 | MortonSpread3(cell.z);
  return NodeKey((uint64_t{1} << (3 * level)) | path);
}

Cell NodeKey::cell() const {
  const uint64_t p = path();
  return Cell{MortonCompact3(p >> 2), MortonCompact3(p >> 1), MortonCompact3(p)};
}

}  // namespace pcm

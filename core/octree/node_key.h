// A node's identity in the octree: its level and octant path a1..am (ALGORITHMS.md §1), packed as
// a locational code with a sentinel bit: value = (1 << 3*level) | path. The root is 1.
// Octant bits are (x, y, z) from high to low, so de-interleaving the path gives the node's
// integer cell (x, y, z) at its level. Keys of one level sort in Morton order.
#pragma once

#include <array>
#include <cassert>
#include <cstdint>

namespace pcm {

inline constexpr int kMaxOctreeDepth = 21;  // 3 * 21 + 1 sentinel bit = 64 bits

struct Cell {
  uint32_t x = 0, y = 0, z = 0;
  friend bool operator==(const Cell&, const Cell&) = default;
};

class NodeKey {
 public:
  constexpr NodeKey() = default;  // the root
  static constexpr NodeKey FromValue(uint64_t value) { return NodeKey(value); }
  // REQUIRES: level <= kMaxOctreeDepth and x, y, z < 2^level.
  static NodeKey FromCell(int level, Cell cell);

  constexpr uint64_t value() const { return value_; }
  int level() const;
  uint64_t path() const { return value_ ^ (uint64_t{1} << (3 * level())); }
  Cell cell() const;

  // REQUIRES: level() < kMaxOctreeDepth, octant < 8.
  NodeKey Child(int octant) const {
    assert(octant >= 0 && octant < 8);
    return NodeKey((value_ << 3) | static_cast<uint64_t>(octant));
  }
  // REQUIRES: not the root.
  NodeKey Parent() const { return NodeKey(value_ >> 3); }
  int Octant() const { return static_cast<int>(value_ & 7); }
  // The ancestor (or self) at `level`. REQUIRES: level <= level().
  NodeKey AncestorAt(int level) const { return NodeKey(value_ >> (3 * (this->level() - level))); }
  bool Contains(NodeKey other) const {
    return other.level() >= level() && other.AncestorAt(level()) == *this;
  }

  friend constexpr bool operator==(NodeKey a, NodeKey b) { return a.value_ == b.value_; }
  friend constexpr auto operator<=>(NodeKey a, NodeKey b) { return a.value_ <=> b.value_; }

 private:
  explicit constexpr NodeKey(uint64_t value) : value_(value) {}
  uint64_t value_ = 1;
};

}  // namespace pcm

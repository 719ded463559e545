// A node's identity in the octree: its level and octant path a1..am (docs/algorithms.md §1), packed
// as a locational code with a sentinel bit: value = (1 << 3*level) | path. The root is 1. Octant
// bits are (x, y, z) from high to low, so de-interleaving the path gives the node's integer cell
// (x, y, z) at its level. Keys of one level sort in Morton order.
#pragma once

#include <array>
#include <bit>
#include <cassert>
#include <cstdint>

namespace pcm {

inline constexpr int kMaxOctreeDepth = 21;  // 3 * 21 + 1 sentinel bit = 64 bits

// Spreads the low kMaxOctreeDepth (21) bits of v so that bit i moves to bit 3i: the x, y or z
// share of a Morton path (shift the result left by 2, 1 or 0).
constexpr uint64_t MortonSpread3(uint32_t v) {
  uint64_t w = v & 0x1fffffu;
  w = (w | w << 32) & 0x1f00000000ffffULL;
  w = (w | w << 16) & 0x1f0000ff0000ffULL;
  w = (w | w << 8) & 0x100f00f00f00f00fULL;
  w = (w | w << 4) & 0x10c30c30c30c30c3ULL;
  w = (w | w << 2) & 0x1249249249249249ULL;
  return w;
}

// The inverse of MortonSpread3: gathers bits 0, 3, 6, ... of v into the low 21 bits.
constexpr uint32_t MortonCompact3(uint64_t v) {
  v &= 0x1249249249249249ULL;
  v = (v ^ (v >> 2)) & 0x10c30c30c30c30c3ULL;
  v = (v ^ (v >> 4)) & 0x100f00f00f00f00fULL;
  v = (v ^ (v >> 8)) & 0x1f0000ff0000ffULL;
  v = (v ^ (v >> 16)) & 0x1f00000000ffffULL;
  v = (v ^ (v >> 32)) & 0x1fffffULL;
  return static_cast<uint32_t>(v);
}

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
  int level() const { return (std::bit_width(value_) - 1) / 3; }
  uint64_t path() const { return value_ ^ (uint64_t{1} << (3 * level())); }
  Cell cell() const;

  // REQUIRES: level() < kMaxOctreeDepth, octant < 8.
  NodeKey Child(int octant) const {
    assert(level() < kMaxOctreeDepth);
    assert(octant >= 0 && octant < 8);
    return NodeKey((value_ << 3) | static_cast<uint64_t>(octant));
  }
  // REQUIRES: not the root.
  NodeKey Parent() const {
    assert(value_ > 1);
    return NodeKey(value_ >> 3);
  }
  int Octant() const { return static_cast<int>(value_ & 7); }
  // The ancestor (or self) at `level`. REQUIRES: level <= level().
  NodeKey AncestorAt(int level) const { return NodeKey(value_ >> (3 * (this->level() - level))); }
  bool Contains(NodeKey other) const {
    return other.level() >= level() && other.AncestorAt(level()) == *this;
  }

  // The half-open interval [MortonBegin(), MortonEnd()) of kMaxOctreeDepth paths (Morton codes
  // of the finest cells) that this node covers: path << 3 * (kMaxOctreeDepth - level). Nodes
  // that do not contain one another have disjoint intervals; sorting such nodes by MortonBegin()
  // puts them in Morton (depth-first, octant 0..7) order, whatever their levels.
  uint64_t MortonBegin() const {
    // The sentinel bit 3 * level() shifted up to bit 3 * kMaxOctreeDepth, then cleared: no
    // division by 3, for the searches that call this in their inner loops.
    const int shift = 3 * kMaxOctreeDepth + 1 - std::bit_width(value_);
    return (value_ << shift) ^ (uint64_t{1} << (3 * kMaxOctreeDepth));
  }
  uint64_t MortonEnd() const { return (path() + 1) << (3 * (kMaxOctreeDepth - level())); }

  friend constexpr bool operator==(NodeKey a, NodeKey b) { return a.value_ == b.value_; }
  friend constexpr auto operator<=>(NodeKey a, NodeKey b) { return a.value_ <=> b.value_; }

 private:
  explicit constexpr NodeKey(uint64_t value) : value_(value) {}
  uint64_t value_ = 1;
};

}  // namespace pcm

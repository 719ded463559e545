// The tiles of a tiled simplification side by side: their index, and the halo a tile's analysis
// reads from the tiles that touch it (the leaves of theirs that touch its cube). Private to
// core/simplify.
#pragma once

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <span>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/point_batch.h"
#include "core/octree/node_key.h"
#include "core/octree/octree.h"
#include "core/simplify/tile_keeper.h"

namespace pcm::simplify_internal {

// Where a leaf is: its tile and its index there.
struct LeafPlace {
  uint32_t tile = 0;
  uint32_t leaf = 0;
  friend bool operator<(const LeafPlace& a, const LeafPlace& b) {
    return a.tile < b.tile || (a.tile == b.tile && a.leaf < b.leaf);
  }
};

// The tiles' nodes, in Morton order.
class TileIndex {
 public:
  explicit TileIndex(std::vector<NodeKey> keys) : keys_(std::move(keys)) {}
  size_t size() const { return keys_.size(); }
  NodeKey operator[](size_t t) const { return keys_[t]; }

  // The first tile whose node starts at or after the Morton code `code`.
  size_t FirstAtOrAfter(uint64_t code) const {
    return std::partition_point(keys_.begin(), keys_.end(),
                                [&](NodeKey k) { return k.MortonBegin() < code; }) -
           keys_.begin();
  }
  // The tile holding node `key`. REQUIRES: one does.
  uint32_t TileOf(NodeKey key) const {
    const uint64_t code = key.MortonBegin();
    const size_t t = std::partition_point(keys_.begin(), keys_.end(),
                                          [&](NodeKey k) { return k.MortonBegin() <= code; }) -
                     keys_.begin() - 1;
    assert(keys_[t].Contains(key));
    return static_cast<uint32_t>(t);
  }

 private:
  std::vector<NodeKey> keys_;
};

// The index of the leaf `key` among `leaves` (Morton order). REQUIRES: it is there.
uint32_t LeafIndexOf(std::span<const Leaf> leaves, NodeKey key);

// A tile with the leaves of the other tiles that touch it: what its analysis reads.
struct TileWithHalo {
  PointBatch points;
  Octree tree;
  uint32_t own_begin = 0;
  uint32_t own_end = 0;
};

// The leaves of a tile's subtree that touch its cube's faces: the only ones another tile's can
// touch, so the only ones a neighbour's halo reads.
std::vector<Leaf> LeavesOnFaces(NodeKey tile, std::span<const Leaf> leaves);

// Tile t with its halo: the leaves of `on_faces` (per tile, LeavesOnFaces) of the tiles touching
// it that touch its cube, read through the keeper, in Morton order around t's own leaves.
Result<TileWithHalo> GatherHalo(const TileKeeper& keeper, const TileIndex& tiles,
                                const std::vector<std::vector<Leaf>>& on_faces, size_t t,
                                const SortedTile& own, const Cube& root);

}  // namespace pcm::simplify_internal

// How the tiled engine cuts a cloud: into tiles that are nodes of the one global octree, each
// holding at most a budget of points, found from point counts on a coarse level of that octree
// (PotreeConverter 2's passes: count into a grid, then merge cells into chunks). Because tiles
// are nodes of the global tree and every tile's parent holds more than the budget (so more than
// a leaf's capacity), the leaves inside a tile are exactly the global tree's leaves there.
#pragma once

#include <cstdint>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/geometry/point_batch.h"
#include "core/octree/node_key.h"
#include "core/octree/octree.h"

namespace pcm {

// Point counts per occupied cell of one level of the octree over `root`, kept sparse (a surface
// occupies few of the 8^level cells). Not thread-safe: count chunks on separate instances and
// Merge them; the result does not depend on how the points were split.
class CellCounts {
 public:
  // REQUIRES: 0 <= level <= kMaxOctreeDepth.
  CellCounts(const Cube& root, int level);

  const Cube& root() const { return root_; }
  int level() const { return level_; }

  void Add(std::span<const Vec3f> points);
  // REQUIRES: other has the same root and level.
  void Merge(const CellCounts& other);

  uint64_t total() const { return total_; }
  // (the cell's Morton path at level(), its point count), ascending by path, counts > 0.
  std::span<const std::pair<uint64_t, uint64_t>> cells() const;

 private:
  void Flush() const;  // folds counts_ into cells_

  Cube root_;
  int level_ = 0;
  uint64_t total_ = 0;
  // Counted cells by path, not yet in cells_: a coarse level has few occupied cells, so a hash
  // map beats sorting the points' paths.
  mutable std::unordered_map<uint64_t, uint64_t> counts_;
  mutable std::vector<std::pair<uint64_t, uint64_t>> cells_;
};

struct Tile {
  NodeKey key;
  uint64_t points = 0;
};

struct TilePlan {
  int count_level = 0;
  std::vector<Tile> tiles;  // disjoint nodes, in Morton order, holding every counted point
  uint64_t oversized = 0;   // tiles above the budget: count-level cells that alone hold more

  // Index of the tile holding p (by p's count-level cell), or -1 when no tile covers that cell
  // (p was not among the counted points).
  int64_t TileOf(const Cube& root, const Vec3f& p) const;
};

// The coarsest nodes holding at most `budget` points each. A count-level cell that holds more
// is a tile by itself (counted in `oversized`): the plan cannot cut finer than its counts.
// REQUIRES: budget >= 1.
TilePlan PlanTiles(const CellCounts& counts, uint64_t budget);

// A count level for about `points` points and tiles of `budget` points: cells of a surface then
// hold about budget / 16 points each, so tiles are rarely oversized. In [1, 10] (at most about
// a million occupied cells on a surface).
int CountLevelFor(uint64_t points, uint64_t budget);

}  // namespace pcm

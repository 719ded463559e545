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

// Levels up to this are counted and looked up in flat tables over all their cells (8^6 of them:
// 2 MiB of counts, 1 MiB of tile indices); deeper levels, sparsely.
inline constexpr int kDenseCountLevel = 6;

// Point counts per occupied cell of one level of the octree over `root`. Not thread-safe: count
// chunks on separate instances and Merge them; the result does not depend on how the points were
// split.
class CellCounts {
 public:
  // REQUIRES: 0 <= level <= kMaxOctreeDepth.
  CellCounts(const Cube& root, int level);

  const Cube& root() const { return root_; }
  int level() const { return cells_of_.level(); }

  void Add(std::span<const Vec3f> points);
  // REQUIRES: other has the same root and level.
  void Merge(const CellCounts& other);

  uint64_t total() const { return total_; }
  // (the cell's Morton path at level(), its point count), ascending by path, counts > 0.
  std::span<const std::pair<uint64_t, uint64_t>> cells() const;

 private:
  void Flush() const;  // folds dense_ or sparse_ into cells_

  Cube root_;
  LevelCells cells_of_;
  uint64_t total_ = 0;
  // Counts not yet in cells_: per cell of the level up to kDenseCountLevel; deeper, by path in a
  // hash map (a surface occupies few of the 8^level cells).
  mutable std::vector<uint64_t> dense_;
  mutable std::unordered_map<uint64_t, uint64_t> sparse_;
  mutable bool unfolded_ = false;  // counts were added since the last Flush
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
  // The same for a count-level cell, by its Morton path.
  int64_t TileOfPath(uint64_t path) const;
};

// TilePlan::TileOf for every point of a cloud: a table of the count level's cells when that level
// is at most kDenseCountLevel, else the plan's search. Read-only once made: share it between
// threads. REQUIRES: the plan outlives it.
class TileLookup {
 public:
  TileLookup(const TilePlan& plan, const Cube& root);

  int64_t TileOf(const Vec3f& p) const {
    const uint64_t path = cells_of_.PathOf(p);
    return table_.empty() ? plan_.TileOfPath(path) : table_[path];
  }

 private:
  const TilePlan& plan_;
  LevelCells cells_of_;
  std::vector<int32_t> table_;  // per count-level cell: its tile, or -1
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

// Where SimplifyTiled keeps each tile between its passes: in memory for a cloud that fits, or as
// blobs in a TileScratch (the tiled engine's work directory), so that only the tiles in flight are
// in memory. Private to core/simplify.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/point_batch.h"
#include "core/octree/octree.h"
#include "core/simplify/budget.h"
#include "core/simplify/leaf_selection.h"
#include "core/simplify/simplify.h"
#include "core/simplify/tile_analysis.h"

namespace pcm::simplify_internal {

// A tile's points in leaf order and its subtree (the global tree's leaves there).
struct SortedTile {
  PointBatch points;  // positions
  Octree tree;
  std::span<const Leaf> leaves() const { return tree.leaves(); }
};

class TileKeeper {
 public:
  // Keeps tiles in memory when `scratch` is null. `scratch` must outlive this. `root`: the
  // global octree's, which the tiles' subtrees read back from the scratch are over.
  TileKeeper(TileScratch* scratch, size_t tiles, const Cube& root);
  TileKeeper(const TileKeeper&) = delete;
  TileKeeper& operator=(const TileKeeper&) = delete;
  ~TileKeeper();

  // Thread-safe for distinct tiles; the getters, for any tiles once put.
  Status PutSorted(size_t tile, SortedTile sorted);
  Result<std::shared_ptr<const SortedTile>> Sorted(size_t tile) const;
  // The tile's subtree alone (its leaves), without its points.
  Result<std::shared_ptr<const Octree>> Leaves(size_t tile) const;
  // The points of `leaves` (some of the tile's), one after another.
  Result<std::vector<Vec3f>> PointsOf(size_t tile, std::span<const Leaf> leaves) const;

  // The tile's positions and leaves for a pass that reads every tile in turn: into `reuse`'s
  // buffers from the scratch (no allocation once they are large enough), or the kept tile's own.
  struct Points {
    std::vector<Leaf> leaves;  // buffers, at least as large as the tile
    std::vector<Vec3f> positions;
    size_t leaf_count = 0;
    size_t point_count = 0;
    std::shared_ptr<const SortedTile> kept;  // in memory
    std::span<const Leaf> Leaves() const {
      return kept ? kept->leaves() : std::span<const Leaf>(leaves.data(), leaf_count);
    }
    std::span<const Vec3f> Positions() const {
      return kept ? std::span<const Vec3f>(kept->points.positions())
                  : std::span<const Vec3f>(positions.data(), point_count);
    }
  };
  Status LoadPoints(size_t tile, Points& reuse) const;

  Status PutResults(size_t tile, LeafResults results);
  Result<std::shared_ptr<const LeafResults>> Results(size_t tile) const;

  // The budget of each of the tile's leaves (core/simplify/budget.h), replaced as merges from
  // other tiles add to it.
  Status PutBudgets(size_t tile, std::vector<LeafBudget> budgets);
  Result<std::vector<LeafBudget>> Budgets(size_t tile) const;

  // Forgets a tile once its output is made.
  void Drop(size_t tile);

 private:
  // The sorted blob's leaves and positions into the given spans, their sizes as PutSorted wrote.
  Status ReadSorted(size_t tile, std::span<Leaf> leaves, std::span<Vec3f> positions) const;

  TileScratch* scratch_;
  Cube root_;
  std::vector<uint64_t> leaf_counts_;   // per tile, for ranged reads of its points
  std::vector<uint64_t> point_counts_;  // per tile
  std::vector<std::shared_ptr<const SortedTile>> sorted_;    // in memory
  std::vector<std::shared_ptr<const LeafResults>> results_;  // in memory
  std::vector<std::vector<LeafBudget>> budgets_;             // in memory
};

}  // namespace pcm::simplify_internal

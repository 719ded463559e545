// The points flat regions keep: one original point per occupied cell of a uniform grid, with
// the cell size searched so that the cells number the flat budget. At rates below one point a
// leaf, per-leaf rounding leaves holes wherever neighbouring leaves all round down; a grid
// spaces the kept points as evenly as a voxel grid does (docs/algorithms.md §3: "flat leaves are
// merged with flat neighbours"), while keeping original points rather than centroids.
//
// The grid is one over the whole cloud, which the tiled engine holds as tiles (nodes of the
// global octree). Its decisions (the cell size, how many points each cell keeps, and the cells
// that straddle tiles) are made once over every tile (FlatGridPlan::Make); then each tile picks
// its own points (FlatGridPlan::SelectIn). The result does not depend on the tiling.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/point_batch.h"
#include "core/octree/octree.h"

namespace pcm {

// One tile's grid points: the points of its leaves with a nonzero density (1, 2 or 3: a leaf of
// density d is sampled on cells of side s / sqrt(d), so it keeps about d times as many points per
// area; thesis §4.4.3).
struct GridTile {
  std::span<const Vec3f> positions;  // the tile's points, its leaves' in Morton order
  std::span<const Leaf> leaves;      // begin/count index `positions`
  std::span<const uint8_t> density;  // per leaf, in [0, 3]
  NodeKey key;                       // the tile's node; the root for a whole cloud
  uint64_t first_point = 0;          // the global index of positions[0]: tiles' points in order
};

// The grid points' number and, from their leaves' levels, an estimate of their area: where the
// cell-size search starts. Tallied tile by tile as whole numbers, so the same however the cloud is
// tiled.
class GridExtent {
 public:
  void Add(std::span<const Leaf> leaves, std::span<const uint8_t> density);
  void Add(const GridExtent& other);
  uint64_t points() const { return points_; }
  double Area(const Cube& root) const;  // Σ leaf side² × density

 private:
  uint64_t points_ = 0;
  std::array<uint64_t, kMaxOctreeDepth + 1> density_by_level_{};
};

// How a visitor calls visit: tile after tile in Morton order, or on several tiles at once on
// different threads (visit must then be thread-safe).
enum class TileOrder { kInOrder, kConcurrent };

// Calls visit on every tile, as `order` says, and returns the first error, of loading a tile or
// of visit. The plan visits the tiles a few times (about one pass per step of its cell-size
// search).
using GridTileVisitor =
    std::function<Status(TileOrder order, const std::function<Status(const GridTile&)>& visit)>;

class FlatGridPlan {
 public:
  // Plans the choice of `count` points among all tiles' grid points: each occupied cell keeps the
  // point nearest the centre of its points' bounding box (which bounds the distance to the cell's
  // farthest point better than the mean does); the cell side s is searched so that the cell count
  // comes within 0.5 % below `count`, and the remaining points go to the cells holding most
  // points per kept point, each the point farthest from those the cell keeps. All points when
  // `count` reaches their number. Deterministic. Memory: the cells straddling tiles, and with a
  // single tile its cells (about 60 bytes a kept point).
  // `extent` sums GridExtent::Add over every tile.
  static Result<FlatGridPlan> Make(const Cube& root, size_t tiles, uint64_t count,
                                   const GridExtent& extent, const GridTileVisitor& for_each_tile);

  FlatGridPlan(FlatGridPlan&&) noexcept;
  FlatGridPlan& operator=(FlatGridPlan&&) noexcept;
  ~FlatGridPlan();

  // The chosen points of `tile` (one of those Make visited): indices into tile.positions,
  // ascending. Once a tile. Thread-safe for the tiles of many; a single tile takes over the cells
  // the plan kept for it, which are freed as it returns.
  std::vector<uint32_t> SelectIn(const GridTile& tile);

  struct State;

 private:
  explicit FlatGridPlan(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace pcm

// The flat grid's cells (core/simplify/flat_grid.h): the grid's keys, an index from keys to dense
// cell numbers, the grid points of a tile, and the gathering of a tile's occupied cells with
// their points' boxes. Private to core/simplify.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <tbb/parallel_for.h>

#include "core/base/prefault.h"
#include "core/geometry/point_batch.h"
#include "core/octree/octree.h"
#include "core/simplify/flat_grid.h"

namespace pcm::simplify_internal {

inline constexpr uint64_t kNoKey = ~uint64_t{0};
inline constexpr uint32_t kNoCell = std::numeric_limits<uint32_t>::max();
inline constexpr int kAxisBits = 20;
inline constexpr uint64_t kAxisMax = (uint64_t{1} << kAxisBits) - 1;

// Open-addressing map from cell keys to dense cell indices, numbered in order of first insertion.
// Linear probing over a table 1.6 times the expected size (any size: slots by multiply-shift).
// Points arrive in Morton order, so runs of them share a cell: the last cell found is remembered.
class CellIndex {
 public:
  void Clear(size_t expected) {
    const size_t capacity = std::max<size_t>(1024, expected + expected / 2 + expected / 10);
    AssignForWriting(slots_, capacity, Entry{});
    size_ = 0;
    last_ = Entry{};
  }
  size_t size() const { return size_; }

  uint32_t Insert(uint64_t key) {
    if (key == last_.key) return last_.cell;
    if (5 * (size_ + 1) > 4 * slots_.size()) Grow();  // load at most 0.8
    size_t slot = Slot(key);
    while (slots_[slot].key != kNoKey) {
      if (slots_[slot].key == key) return (last_ = slots_[slot]).cell;
      slot = Next(slot);
    }
    slots_[slot] = Entry{key, static_cast<uint32_t>(size_++)};
    return (last_ = slots_[slot]).cell;
  }

  uint32_t Find(uint64_t key) const {
    for (size_t slot = Slot(key); slots_[slot].key != kNoKey; slot = Next(slot)) {
      if (slots_[slot].key == key) return slots_[slot].cell;
    }
    return kNoCell;
  }

  // Calls visit(key, cell) for every cell, in slot order.
  template <typename Visit>
  void ForEach(Visit visit) const {
    for (const Entry& e : slots_) {
      if (e.key != kNoKey) visit(e.key, e.cell);
    }
  }

 private:
#pragma pack(push, 4)  // 12 bytes a slot, not 16
  struct Entry {
    uint64_t key = kNoKey;
    uint32_t cell = kNoCell;
  };
#pragma pack(pop)
  size_t Slot(uint64_t key) const {
    key ^= key >> 31;  // splitmix64's finaliser
    key *= 0x7fb5d329728ea185ULL;
    key ^= key >> 27;
    key *= 0x81dadef4bc2dd44dULL;
    key ^= key >> 33;
    return static_cast<size_t>((static_cast<unsigned __int128>(key) * slots_.size()) >> 64);
  }
  size_t Next(size_t slot) const { return slot + 1 == slots_.size() ? 0 : slot + 1; }
  void Grow() {
    std::vector<Entry> old;
    AssignForWriting(old, 2 * slots_.size(), Entry{});
    old.swap(slots_);
    for (const Entry& e : old) {
      if (e.key == kNoKey) continue;
      size_t slot = Slot(e.key);
      while (slots_[slot].key != kNoKey) slot = Next(slot);
      slots_[slot] = e;
    }
  }

  std::vector<Entry> slots_ = std::vector<Entry>(1024);
  size_t size_ = 0;
  Entry last_;
};

// A grid of `cells_per_side` cells along the root cube's side for density-1 points, and
// sqrt(density) times more for denser ones. The density is part of the key: regions of
// different density are gridded separately.
class Grid {
 public:
  Grid(const Cube& root, double cells_per_side) : origin_(root.min) {
    for (int d = 1; d <= 3; ++d) scale_[d] = cells_per_side * std::sqrt(double(d)) / root.side;
  }

  // A point's cell, and where it lies in the cell in 1/65535ths of the cell's side per axis.
  struct Place {
    uint64_t key = 0;
    std::array<uint16_t, 3> in_cell{};
  };
  // Whether no point outside the cube `tile` can fall into cell `key`: the cell lies inside the
  // tile with a cell's margin on every side, so rounding near the tile's faces cannot matter.
  bool Inside(uint64_t key, const Vec3d& tile_min, double tile_side) const {
    const double scale = scale_[key >> (3 * kAxisBits)];
    for (int k = 0; k < 3; ++k) {
      const double cell = double((key >> (k * kAxisBits)) & kAxisMax);
      const double lo = (tile_min[k] - origin_[k]) * scale;
      if (!(cell - 1 >= lo && cell + 2 <= lo + tile_side * scale)) return false;
    }
    return true;
  }

  Place Locate(const Vec3f& p, uint8_t density) const {
    const double scale = scale_[density];
    Place place;
    place.key = uint64_t{density} << (3 * kAxisBits);
    for (int k = 0; k < 3; ++k) {
      const double at = (double(p[k]) - origin_[k]) * scale;
      const double cell = std::clamp(std::floor(at), 0.0, double(kAxisMax));
      place.key |= static_cast<uint64_t>(cell) << (k * kAxisBits);
      place.in_cell[k] = static_cast<uint16_t>(std::clamp((at - cell) * 65535.0, 0.0, 65535.0));
    }
    return place;
  }

 private:
  Vec3d origin_;
  double scale_[4] = {0, 0, 0, 0};
};

// The bounding box of a cell's points, in the cell's own 16-bit coordinates (Grid::Place).
struct CellBox {
  std::array<uint16_t, 3> lo = {65535, 65535, 65535};
  std::array<uint16_t, 3> hi = {0, 0, 0};
  void Extend(const std::array<uint16_t, 3>& q) {
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], q[k]), hi[k] = std::max(hi[k], q[k]);
  }
  void Extend(const CellBox& other) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], other.lo[k]), hi[k] = std::max(hi[k], other.hi[k]);
    }
  }
  // Squared distance from q to the box centre, in the cell's units.
  float CentreDistance(const std::array<uint16_t, 3>& q) const {
    float sum = 0;
    for (int k = 0; k < 3; ++k) {
      const float d = float(q[k]) - 0.5f * (float(lo[k]) + float(hi[k]));
      sum += d * d;
    }
    return sum;
  }
};

// Consecutive leaves holding about this many grid points are one task.
inline constexpr uint64_t kChunkPoints = 1 << 15;

// The grid's points: which leaves, cut into chunks of consecutive leaves for parallel passes.
struct GridPoints {
  std::span<const Vec3f> positions;
  std::span<const Leaf> leaves;
  std::span<const uint8_t> density;
  std::vector<size_t> chunk_begin;  // leaf index where each chunk starts; last entry = leaves
  uint64_t total = 0;

  GridPoints(std::span<const Vec3f> p, std::span<const Leaf> l, std::span<const uint8_t> d)
      : positions(p), leaves(l), density(d) {
    uint64_t in_chunk = 0;
    for (size_t i = 0; i < leaves.size(); ++i) {
      if (density[i] == 0) continue;
      if (chunk_begin.empty() || in_chunk >= kChunkPoints) chunk_begin.push_back(i), in_chunk = 0;
      in_chunk += leaves[i].count;
      total += leaves[i].count;
    }
    chunk_begin.push_back(leaves.size());
  }
  size_t chunks() const { return chunk_begin.size() - 1; }

  // Calls visit(point index, density) for every grid point of chunk `c`, in order.
  template <typename Visit>
  void ForEachIn(size_t c, Visit visit) const {
    for (size_t i = chunk_begin[c]; i < chunk_begin[c + 1]; ++i) {
      if (density[i] == 0) continue;
      for (uint32_t p = leaves[i].begin; p < leaves[i].begin + leaves[i].count; ++p) {
        visit(p, density[i]);
      }
    }
  }
  template <typename Visit>
  void ForEach(Visit visit) const {
    for (size_t c = 0; c < chunks(); ++c) ForEachIn(c, visit);
  }
  // Runs body(chunk) for every chunk, in parallel.
  template <typename Body>
  void ForChunks(Body body) const {
    tbb::parallel_for(size_t{0}, chunks(), body);
  }
};

// Where a gathering runs: over the chunks of the points on all threads, or on the calling thread
// alone (when tiles are gathered concurrently).
enum class GatherOn { kAllThreads, kThisThread };

// The occupied cells: their index, their points' boxes and counts. On all threads, chunks are
// gathered into local tables, each merged into `index` as it finishes, so cell numbers depend on
// scheduling; nothing chosen from them does.
size_t GatherCells(const GridPoints& points, const Grid& grid, size_t expected, GatherOn on,
                   CellIndex& index, std::vector<CellBox>& boxes, std::vector<uint32_t>& members);

// A tile's cells on one grid: their index, each cell's key, its points' box and count; and whether
// each lies inside the tile (Grid::Inside) or may straddle it.
struct TileCells {
  CellIndex index;
  std::vector<CellBox> boxes;
  std::vector<uint32_t> members;
  std::vector<uint64_t> keys;
  std::vector<uint8_t> inside;
  size_t size() const { return keys.size(); }
};

// Fills `cells` (reusing its buffers, as the cell-size search gathers pass after pass). About
// `cells_per_point` cells are expected for each of the tile's grid points.
void GatherTileCells(const GridTile& tile, const Grid& grid, const Cube& root, bool one_tile,
                     GatherOn on, double cells_per_point, TileCells& cells);
TileCells GatherTileCells(const GridTile& tile, const Grid& grid, const Cube& root, bool one_tile,
                          GatherOn on, double cells_per_point);

}  // namespace pcm::simplify_internal

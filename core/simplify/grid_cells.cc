#include "core/simplify/grid_cells.h"

#include <mutex>

#include <tbb/enumerable_thread_specific.h>

namespace pcm::simplify_internal {

namespace {

// Adds a point at `place` to `cell`, the next new cell when it equals boxes.size().
inline void AddToCell(uint32_t cell, const Grid::Place& place, std::vector<CellBox>& boxes,
                      std::vector<uint32_t>& members) {
  if (cell == boxes.size()) boxes.emplace_back(), members.push_back(0);
  boxes[cell].Extend(place.in_cell);
  ++members[cell];
}

}  // namespace

size_t GatherCells(const GridPoints& points, const Grid& grid, size_t expected, GatherOn on,
                   CellIndex& index, std::vector<CellBox>& boxes, std::vector<uint32_t>& members) {
  index.Clear(expected);
  boxes.clear();
  members.clear();
  // Not doubling as they grow: about `expected` cells will come.
  ReserveForWriting(boxes, expected);
  ReserveForWriting(members, expected);
  if (on == GatherOn::kThisThread) {
    points.ForEach([&](uint32_t p, uint8_t d) {
      const Grid::Place place = grid.Locate(points.positions[p], d);
      AddToCell(index.Insert(place.key), place, boxes, members);
    });
    return index.size();
  }
  std::mutex merge;
  struct Local {
    CellIndex index;
    std::vector<CellBox> boxes;
    std::vector<uint32_t> members;
  };
  tbb::enumerable_thread_specific<Local> locals;
  points.ForChunks([&](size_t c) {
    Local& local = locals.local();
    local.index.Clear(kChunkPoints / 4);
    local.boxes.clear();
    local.members.clear();
    points.ForEachIn(c, [&](uint32_t p, uint8_t d) {
      const Grid::Place place = grid.Locate(points.positions[p], d);
      AddToCell(local.index.Insert(place.key), place, local.boxes, local.members);
    });
    const std::lock_guard<std::mutex> lock(merge);
    local.index.ForEach([&](uint64_t key, uint32_t cell) {
      const uint32_t global = index.Insert(key);
      if (global == boxes.size()) boxes.emplace_back(), members.push_back(0);
      boxes[global].Extend(local.boxes[cell]);
      members[global] += local.members[cell];
    });
  });
  return index.size();
}

// Fills `cells` (reusing its buffers, as the cell-size search gathers pass after pass).
void GatherTileCells(const GridTile& tile, const Grid& grid, const Cube& root, bool one_tile,
                     GatherOn on, double cells_per_point, TileCells& cells) {
  const GridPoints points(tile.positions, tile.leaves, tile.density);
  // A table no larger than it needs stays in cache; it grows if the guess is short.
  const auto expected = static_cast<size_t>(double(points.total) * cells_per_point * 1.1) + 1024;
  GatherCells(points, grid, expected, on, cells.index, cells.boxes, cells.members);
  cells.keys.resize(cells.index.size());
  cells.index.ForEach([&](uint64_t key, uint32_t cell) { cells.keys[cell] = key; });
  cells.inside.assign(cells.keys.size(), 1);
  if (!one_tile) {
    const Vec3d tile_min = root.NodeMin(tile.key);
    const double tile_side = root.CellSide(tile.key.level());
    for (size_t c = 0; c < cells.keys.size(); ++c) {
      cells.inside[c] = grid.Inside(cells.keys[c], tile_min, tile_side);
    }
  }
}

TileCells GatherTileCells(const GridTile& tile, const Grid& grid, const Cube& root, bool one_tile,
                          GatherOn on, double cells_per_point) {
  TileCells cells;
  GatherTileCells(tile, grid, root, one_tile, on, cells_per_point, cells);
  return cells;
}

}  // namespace pcm::simplify_internal

#include "core/simplify/grid_cells.h"

#include <mutex>

#include <tbb/enumerable_thread_specific.h>

namespace pcm::simplify_internal {

// The occupied cells: their index and, when `boxes` is given, their points' boxes and counts.
// Chunks are gathered in parallel into local tables, each merged into `index` as it finishes,
// so cell numbers depend on scheduling; nothing chosen from them does.
size_t GatherCells(const GridPoints& points, const Grid& grid, size_t expected, CellIndex& index,
                   std::vector<CellBox>* boxes, std::vector<uint32_t>* members) {
  index.Clear(expected);
  if (boxes) {
    boxes->clear();
    members->clear();
    // Not doubling as they grow: about `expected` cells will come.
    ReserveForWriting(*boxes, expected);
    ReserveForWriting(*members, expected);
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
      const uint32_t cell = local.index.Insert(place.key);
      if (!boxes) return;
      if (cell == local.boxes.size()) local.boxes.emplace_back(), local.members.push_back(0);
      local.boxes[cell].Extend(place.in_cell);
      ++local.members[cell];
    });
    const std::lock_guard<std::mutex> lock(merge);
    local.index.ForEach([&](uint64_t key, uint32_t cell) {
      const uint32_t global = index.Insert(key);
      if (!boxes) return;
      if (global == boxes->size()) boxes->emplace_back(), members->push_back(0);
      (*boxes)[global].Extend(local.boxes[cell]);
      (*members)[global] += local.members[cell];
    });
  });
  return index.size();
}

// Fills `cells` (reusing its buffers, as the cell-size search gathers pass after pass).
void GatherTileCells(const GridTile& tile, const Grid& grid, const Cube& root, bool one_tile,
                     bool with_boxes, double cells_per_point, TileCells& cells) {
  const GridPoints points(tile.positions, tile.leaves, tile.density);
  // A table no larger than it needs stays in cache; it grows if the guess is short.
  const auto expected = static_cast<size_t>(double(points.total) * cells_per_point * 1.1) + 1024;
  GatherCells(points, grid, expected, cells.index, with_boxes ? &cells.boxes : nullptr,
              with_boxes ? &cells.members : nullptr);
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
                          bool with_boxes, double cells_per_point) {
  TileCells cells;
  GatherTileCells(tile, grid, root, one_tile, with_boxes, cells_per_point, cells);
  return cells;
}

}  // namespace pcm::simplify_internal

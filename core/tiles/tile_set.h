// The tiled engine's first three passes (PotreeConverter 2's count / merge / distribute): a
// source's cloud cut into tiles, each a node of the one global octree holding at most a budget
// of points, each in its own file under the job's work directory.
//   pass 1 (spill):      every chunk appended to <work_dir>/spill.pts; the box and count tracked
//   pass 2 (partition):  the spill read back, counted per cell of a coarse level, cells merged
//                        into tiles (core/tiles/tile_plan.h)
//   pass 3 (distribute): the spill read again, each point appended to its tile's file
//                        (core/tiles/tile_files.h); then the spill is removed
// A cloud that fits one tile is held in memory instead and nothing is written.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "core/base/job_context.h"
#include "core/base/status.h"
#include "core/geometry/box.h"
#include "core/geometry/point_batch.h"
#include "core/io/point_stream.h"
#include "core/octree/octree.h"
#include "core/tiles/spill_file.h"
#include "core/tiles/tile_files.h"
#include "core/tiles/tile_plan.h"
#include "core/tiles/tile_storage.h"

namespace pcm {

struct TileSetOptions {
  // The job's own temporary directory; must exist. Receives spill.pts and tile-<index>.pts.
  std::filesystem::path work_dir;
  // Points a tile may hold (>= 1).
  uint64_t tile_budget = 0;
  // A cloud of at most this many points is kept in memory as one tile; 0: tile_budget. A job that
  // processes a single tile with all its cores can afford more than a tile among several.
  uint64_t in_memory_points = 0;
  uint64_t InMemoryPoints() const { return in_memory_points > 0 ? in_memory_points : tile_budget; }
  // Planes kept from the source besides positions: normals / features when asked here and the
  // source has them (CloudInfo::attributes).
  Attributes attributes;
  // Write-buffer memory over all tiles in pass 3 (each tile gets total / tiles, at least one
  // record). Default 64 MiB: fewer, larger appends against more memory.
  size_t distribute_buffer_bytes = size_t{64} << 20;
  // Points read back from the spill at a time in passes 2 and 3 (>= 1). Default 64 k.
  size_t chunk_points = size_t{1} << 16;
  // The root cube's margin (Cube::Around); the global octree's default.
  double margin = OctreeOptions{}.margin;
  // The root cube moved down by this on every axis and grown as much (refinement's shifted
  // rounds, core/refine/refine_round.h); >= 0.
  double root_shift = 0;
  // Sets aside the points outside the fence of the cloud's bulk (core/tiles/outlier_fence.h):
  // the tiles, points() and box() are then those of the other points, exactly as if the outliers
  // had never been in the source, and outliers() counts them. For a job's input.
  bool set_aside_outliers = false;
  // Cube::Around(box, margin), shifted.
  Cube RootAround(const Box3f& box) const {
    Cube cube = Cube::Around(box, margin);
    if (root_shift > 0) {
      cube.min -= Vec3d::Constant(root_shift);
      cube.side += root_shift;
    }
    return cube;
  }
};

// The tiles of one cloud. Move-only. Its files are removed when it is destroyed.
class TileSet {
 public:
  TileSet(TileSet&&) noexcept = default;
  TileSet& operator=(TileSet&&) noexcept = default;
  TileSet(const TileSet&) = delete;
  TileSet& operator=(const TileSet&) = delete;
  ~TileSet() = default;

  // The global octree's root cube: options' RootAround(box()).
  const Cube& root() const { return root_; }
  // The source's info as it was after the source ended (origin final).
  const CloudInfo& info() const { return info_; }
  // The planes the tiles carry: options' attributes that the source has.
  const Attributes& attributes() const { return attributes_; }
  // Points in the tiles (outliers not counted), and their box.
  uint64_t points() const { return points_; }
  const Box3f& box() const { return box_; }
  // Points of the source set aside as outliers (TileSetOptions::set_aside_outliers).
  uint64_t outliers() const { return outliers_; }
  // Tiles in Morton order; a cloud in memory has one, the root node.
  const TilePlan& plan() const { return plan_; }
  size_t tiles() const { return plan_.tiles.size(); }
  // True when the whole cloud fitted one tile: no file was written.
  bool in_memory() const { return files_ == nullptr; }

  // The points of tile `tile` (< tiles()), in source order. In memory, the one batch is moved out
  // on the first Read: a second Read is FAILED_PRECONDITION. OUT_OF_RANGE for a bad index;
  // DATA_LOSS when a tile file does not hold what was written.
  Result<PointBatch> Read(size_t tile);
  // Frees the tile's file (or the in-memory batch) once it has been processed; a later Read of it
  // is FAILED_PRECONDITION.
  void Release(size_t tile);

  // The most the spill and tile files held together (bytes); 0 in memory.
  uint64_t peak_bytes_on_disk() const { return peak_bytes_on_disk_; }

 private:
  friend class TileSetBuilder;
  TileSet() = default;

  Cube root_;
  CloudInfo info_;
  Attributes attributes_;
  uint64_t points_ = 0;
  uint64_t outliers_ = 0;
  Box3f box_;
  TilePlan plan_;
  std::optional<PointBatch> in_memory_;  // the cloud while in_memory() and not yet Read
  std::unique_ptr<TileFiles> files_;     // null when in_memory()
  std::vector<bool> released_;           // per tile
  uint64_t peak_bytes_on_disk_ = 0;
};

// Reads `source` to its end and cuts its cloud into tiles, with files through `storage` under
// options.work_dir. Progress: Phase::kSpill (done = points read, total = the declared count or
// 0), then kPartition and kDistribute (done = points, total = points()), a few hundred reports
// at most. Memory: the tile budget's points (before the cloud is known to be larger), a spill
// buffer of 4 MiB, a chunk, the distribute buffers and the cell counts (a few MiB); never the whole
// cloud once it is larger than a tile.
// Errors: the source's own, unchanged; INVALID_ARGUMENT for bad options, a cloud without points
// or with a non-finite bounding box; RESOURCE_EXHAUSTED (naming the file) for a full disk;
// NOT_FOUND / DATA_LOSS for a spill that cannot be read back; CANCELLED when the context asks
// (checked once a chunk). On any error no file is left in work_dir.
// A source whose declared point count exceeds the budget is spilled from its first chunk (and
// tiled on disk even if it then delivers fewer points). REQUIRES: `storage` outlives the result.
Result<TileSet> BuildTileSet(PointSource& source, TileStorage& storage,
                             const TileSetOptions& options, const JobContext& context);

// As BuildTileSet for a cloud already in finished spill runs (a refinement round's output) whose
// bounding box is known: partitioned and distributed from the runs, without spilling it again.
// The runs' cloud is taken whole (options.set_aside_outliers is ignored).
// `info` is what the runs' source reports (its origin). The runs must carry options.attributes'
// planes and outlive the call.
Result<TileSet> BuildTileSetFromRuns(std::vector<const SpillFile*> runs, const Box3f& box,
                                     const CloudInfo& info, TileStorage& storage,
                                     const TileSetOptions& options, const JobContext& context);

}  // namespace pcm

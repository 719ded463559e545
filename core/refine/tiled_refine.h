// Refinement round by round over a cloud in tiles (the tiled engine, docs/architecture.md "One job,
// end to end"): each round's cloud is cut into tiles of that round's octree, and a tile's points
// make their spokes' new points with two rings of the tree's leaves around it, read from the
// tiles beside it through a global index of leaves. The output is Refine's, byte for byte.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>

#include "core/base/job_context.h"
#include "core/base/status.h"
#include "core/geometry/box.h"
#include "core/geometry/point_batch.h"
#include "core/refine/refine.h"
#include "core/tiles/cloud_tiles.h"

namespace pcm {

// How far a round's cube is moved (down on every axis, and grown as much) from the cube around
// the round's box: 0.4 of the previous round's median leaf side (docs/algorithms.md §4); 0 for the
// first round (previous_leaf_side 0).
double RefineRoundShift(double previous_leaf_side);

struct TiledRoundOptions {
  // Tiles held in memory at once (>= 1), each with two rings of leaves around it.
  size_t max_in_flight = 2;
  // Where tiles wait between passes; null keeps them in memory.
  TileScratch* scratch = nullptr;
};

struct TiledRound {
  RefineRound round;  // points before, spokes, points added
  std::array<uint64_t, kFeatureCount> added_by_feature{};
  double moved_sum = 0;  // distances projection moved the new points
  Box3f box;             // of the round's output: its points and the new ones
  double leaf_side = 0;  // the round tree's median leaf side, which the next round's shift follows
};

// Receives tile t's share of the round, serially in tile order: its points in the leaf order of
// the round's tree, [0, own), then the new points its spokes made. The round's cloud afterwards,
// as Refine holds it, is every tile's own points followed by every tile's new points.
using RoundTileOutput = std::function<Status(size_t tile, const PointBatch& points, size_t own)>;

// One round over `tiles`, whose root must be the round's cube (Cube::Around(box, 1e-3) shifted
// by RefineRoundShift) and whose tiles are nodes of its octree (each tile's parent holding more
// than options.leaf_capacity points, as PlanTiles gives): up to `needed` new points (>= 1), the
// longest spokes when the round has more. Tiles must carry normals, unit (INVALID_ARGUMENT
// otherwise); missing feature tags count as flat. Deterministic for any threads and tiling.
// CANCELLED when asked; the scratch's errors (a full disk) as they come.
Result<TiledRound> RefineRoundTiled(CloudTiles& tiles, uint64_t needed,
                                    const RefineOptions& options, const RoundTileOutput& output,
                                    const JobContext& context = {},
                                    const TiledRoundOptions& run = {});

// Completes stats whose rounds, added_by_feature, input_points, target_points and input_extent
// are set, from the output's extent and the sum of projection distances: output_points,
// target_reached, shortfall, extents' change, mean_projection.
void CompleteRefineStats(RefineStats& stats, const Vec3d& output_extent, double moved_sum);

}  // namespace pcm

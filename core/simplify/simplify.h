// Feature-aware simplification (docs/algorithms.md §1–3): octree, per-leaf PCA and classes, special
// leaves resolved by their neighbours, normals oriented over the leaf graph, the requested rate
// met exactly as a budget, and per-leaf point selection by feature.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/base/job_context.h"
#include "core/base/status.h"
#include "core/features/classify.h"
#include "core/geometry/point_batch.h"
#include "core/octree/octree.h"
#include "core/simplify/leaf_selection.h"
#include "core/tiles/cloud_tiles.h"

namespace pcm {

struct SimplifyOptions {
  // Compaction rate: output points / input points, in (0, 1]. Default 0.1 keeps 10 %.
  double rate = 0.1;
  // When set, the number of output points wanted; overrides `rate`.
  std::optional<uint64_t> target_points{};
  // Seeds every random choice, together with each leaf's key.
  uint64_t seed = 1;
  OctreeOptions octree{};  // leaf_capacity 20 (thesis §4.4.1)
  ClassifyOptions classify{};
  KeepCounts keep{};
};

// INVALID_ARGUMENT naming the option, the value and what is allowed.
Status ValidateSimplifyOptions(const SimplifyOptions& options);

struct SimplifyStats {
  uint64_t input_points = 0;
  uint64_t requested_points = 0;
  uint64_t output_points = 0;
  double requested_rate = 0;
  double achieved_rate = 0;
  // False when the cloud cannot give what was asked; `shortfall` then says why.
  bool target_reached = true;
  std::string shortfall;

  uint64_t leaves = 0;
  std::array<uint64_t, kLeafClassCount> leaves_by_class{};  // flat, crease, corner, special
  std::array<uint64_t, kClassRuleCount> leaves_by_rule{};   // which rule decided (see ClassRule)
  // Special leaves by the class of their neighbourhood, which they are simplified as.
  std::array<uint64_t, kLeafClassCount> special_acting_as{};
  uint64_t special_merged = 0;  // special leaves merged into a crease or corner neighbour
  std::array<uint64_t, kFeatureCount> points_by_feature{};

  double seconds_build = 0;    // octree
  double seconds_analyze = 0;  // PCA, classes, neighbours, special leaves, orientation
  double seconds_select = 0;   // budget and selection
};

struct SimplifyResult {
  PointBatch points;  // positions, unit normals, feature tags; leaves in Morton order
  SimplifyStats stats;
};

// Leaf classes as simplification sees them, for reports and tests. `cloud` and `octree` as
// Octree::Build left them.
struct LeafClasses {
  std::vector<LeafClass> own;      // from the leaf's own points; kSpecial for small leaves
  std::vector<LeafClass> acts_as;  // special leaves: the class of their neighbourhood
};
LeafClasses ClassifyLeaves(const PointBatch& cloud, const Octree& octree,
                           const SimplifyOptions& options);

// Simplifies `cloud` (any attributes; only positions are used): SimplifyTiles with the whole
// cloud as one tile. The result is the same for any number of threads. INVALID_ARGUMENT for an
// empty cloud or bad options, CANCELLED when the context asks.
Result<SimplifyResult> Simplify(PointBatch cloud, const SimplifyOptions& options,
                                const JobContext& context = {});

// A cloud cut into tiles (core/tiles/cloud_tiles.h). Each tile's parent node must hold more than
// kOrientationBlockPoints (4096) and more than a leaf's capacity of points, so a tile's leaves and
// orientation blocks are the whole cloud's there: PlanTiles with a budget of at least 4096 gives
// such tiles.
using SimplifyTiles = CloudTiles;

struct TiledRunOptions {
  // Tiles held in memory at once by each pass (>= 1): it bounds the memory besides the flat
  // grid's density (a byte a leaf) and the links between orientation blocks.
  size_t max_in_flight = 2;
  // Where tiles wait between passes; null keeps them all in memory.
  TileScratch* scratch = nullptr;
};

// Receives each tile's share of the result, tile after tile (so leaves in Morton order), each as
// soon as it and the tiles before it are made.
using SimplifiedTile = std::function<Status(size_t tile, PointBatch&& points)>;

// Simplifies a tiled cloud: the same points, byte for byte, as Simplify of the whole cloud, for
// any tiling. FAILED_PRECONDITION when the tiles break the rule above.
Result<SimplifyStats> SimplifyTiled(SimplifyTiles& tiles, const SimplifyOptions& options,
                                    const SimplifiedTile& output, const JobContext& context = {},
                                    const TiledRunOptions& run = {});

}  // namespace pcm

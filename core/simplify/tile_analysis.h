// Simplification's first pass over one tile (a node of the global octree; the root for a whole
// cloud): per-leaf PCA and classes, special leaves resolved by their neighbours, and orientation's
// first level (core/simplify/orientation.h). Leaves beside the tile (its halo, from the tiles
// around it) are read for their points only, so the tile's results are the whole cloud's there.
// Private to core/simplify.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "core/base/job_context.h"
#include "core/base/status.h"
#include "core/features/classify.h"
#include "core/geometry/point_batch.h"
#include "core/octree/octree.h"
#include "core/simplify/leaf_selection.h"
#include "core/simplify/orientation.h"
#include "core/simplify/simplify.h"

namespace pcm::simplify_internal {

inline constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
// merged_into of a special leaf merged into a leaf of another tile (OutgoingMerge).
inline constexpr uint32_t kElsewhere = kNone - 1;

// What the later steps need of each leaf, kept small: a job may have millions of leaves.
struct LeafSummary {
  LeafClass leaf_class = LeafClass::kSpecial;  // from the leaf's own points
  ClassRule rule = ClassRule::kSpecial;
  // The class the leaf is simplified as: its own, or for a special leaf the class of its
  // neighbourhood (its points and its neighbours').
  LeafClass acts_as = LeafClass::kFlat;
  // §4.4.3: curved flat leaves (λ0 above 0.03, 0.075) keep two or three times as many points;
  // special leaves count as flat.
  uint8_t flat_weight = 1;
  // Special leaves: the crease or corner leaf taking them (a leaf of the tile, or kElsewhere).
  uint32_t merged_into = kNone;
  uint32_t geometry = kNone;  // leaves simplified as crease or corner: their frame's index
};

// A special leaf of the tile merged into a leaf of another tile.
struct OutgoingMerge {
  uint32_t source = 0;  // the tile's leaf
  Leaf source_leaf;     // and where its points are in the tile
  NodeKey target;
};

// A link of orientation leaving its block whose far leaf `b` is another tile's: scored once
// that tile's frame of b is known (TileAnalysis::links holds its place, with bucket kPending).
struct PendingLink {
  LinkEnd a;
  NodeKey b;
};
inline constexpr int8_t kPending = -1;

// A leaf of the tile beside another tile's: what that tile's links to it need.
struct BoundaryFrame {
  NodeKey key;
  LinkEnd end;
  uint32_t part = 0;  // within the tile
};

// What the selection pass reads of the analysis, per leaf of the tile.
struct LeafResults {
  std::vector<LeafSummary> summaries;
  std::vector<Vec3f> normals;  // unit, before orientation
  std::vector<int8_t> sign;    // orientation's first level
  std::vector<uint32_t> part;  // orientation part, numbered within the tile
  // Frames of the leaves simplified as crease or corner, in leaf order (LeafSummary::geometry).
  std::vector<LeafGeometry> geometries;
};

struct TileAnalysis {
  LeafResults leaves;             // kept for the selection pass
  std::vector<float> part_top_z;  // per part: its seed's top z
  // The links leaving blocks, in the order the blocks found them: scored, with parts numbered
  // within the tile; those to other tiles' leaves have bucket kPending, b unknown, and are
  // `pending` in order.
  std::vector<PartLink> links;
  std::vector<PendingLink> pending;
  std::vector<BoundaryFrame> boundary;  // in Morton order
  std::vector<OutgoingMerge> merges_out;
};

// A tile's leaves among others: `cloud` and `tree` hold the tile's leaves, at
// [own_begin, own_end), and its halo around them, all leaves adjacent to the tile's.
struct TileView {
  const PointBatch& cloud;
  const Octree& tree;
  uint32_t own_begin = 0;
  uint32_t own_end = 0;
  NodeKey key;  // the tile's node
};

// CANCELLED, naming the step, as soon as each thread has finished the 256 leaves (or the block)
// it was on when the context asks: one tile may be a whole cloud of millions of points.
Result<TileAnalysis> AnalyzeTile(const TileView& view, const SimplifyOptions& options,
                                 const JobContext& context = {});

}  // namespace pcm::simplify_internal

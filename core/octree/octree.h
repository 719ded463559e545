// The octree of docs/algorithms.md §1, with nodes in flat arrays keyed by NodeKey.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/box.h"
#include "core/geometry/point_batch.h"
#include "core/octree/node_key.h"

namespace pcm {

struct OctreeOptions {
  // Subdivide a node while it holds more than this many points (thesis §4.4.1: about 20).
  int leaf_capacity = 20;
  // Nodes at this level are leaves whatever they hold (so identical points terminate).
  int max_depth = kMaxOctreeDepth;
  // The root cube's side is the largest box extent times (1 + 2 * margin), centred on the box,
  // so no point lies on its outer faces (thesis §7.3).
  double margin = 1e-3;
};

// INVALID_ARGUMENT naming the option and what is allowed.
Status ValidateOctreeOptions(const OctreeOptions& options);

// The root cube, in double so cell boundaries are exact enough at any depth.
struct Cube {
  Vec3d min = Vec3d::Zero();
  double side = 1.0;

  // The cube of docs/algorithms.md §1 around `box`: side = largest extent * (1 + 2 * margin),
  // centred on the box centre, computed in double. A box of zero extent (a single distinct point)
  // gets side max(1, 2^-20 * largest |centre coordinate|), so the point sits mid-cube even at huge
  // coordinates; an empty box gets the default cube (min 0, side 1).
  // REQUIRES: a finite box, margin >= 0.
  static Cube Around(const Box3f& box, double margin);
  // Integer cell of p at `level`, clamped into [0, 2^level): per axis
  // floor((p - min) * ldexp(1 / side, level)), evaluated in double. Scaling by a power of two is
  // exact, so CellOf(p, l) == CellOf(p, kMaxOctreeDepth) >> (kMaxOctreeDepth - l) for every l.
  // Octree::Build quantises with the same arithmetic: a leaf holds exactly the points whose
  // CellOf at the leaf's level is the leaf's cell. NaN coordinates map to cell 0.
  // REQUIRES: level <= kMaxOctreeDepth.
  Cell CellOf(const Vec3f& p, int level) const;
  // Side of a cell at `level`.
  double CellSide(int level) const;
  // Lower corner of a node.
  Vec3d NodeMin(NodeKey key) const;
};

namespace octree_internal {

// One axis of Cube::CellOf: floor((p - min) * scale) clamped into [0, max_cell], where scale is
// 2^level / side and max_cell 2^level - 1. Every octant decision goes through here so that the
// tree and CellOf agree exactly. Branch-free; NaN maps to 0.
inline uint32_t QuantizeAxis(float p, double min, double scale, double max_cell) {
  const double s = (static_cast<double>(p) - min) * scale;
  // std::max(0, NaN) is 0. Truncation is floor on [0, max_cell].
  return static_cast<uint32_t>(std::min(std::max(0.0, s), max_cell));
}

}  // namespace octree_internal

// Cube::CellOf at one level with its scale worked out once, inline: for the passes that place
// every point of a cloud in a cell. Same arithmetic, so the same cells.
class LevelCells {
 public:
  // REQUIRES: 0 <= level <= kMaxOctreeDepth.
  LevelCells(const Cube& cube, int level);

  int level() const { return level_; }
  Cell CellOf(const Vec3f& p) const {
    return Cell{octree_internal::QuantizeAxis(p.x(), min_.x(), scale_, max_cell_),
                octree_internal::QuantizeAxis(p.y(), min_.y(), scale_, max_cell_),
                octree_internal::QuantizeAxis(p.z(), min_.z(), scale_, max_cell_)};
  }
  // NodeKey::FromCell(level(), CellOf(p)).path(): in [0, 8^level).
  uint64_t PathOf(const Vec3f& p) const {
    const Cell c = CellOf(p);
    return MortonSpread3(c.x) << 2 | MortonSpread3(c.y) << 1 | MortonSpread3(c.z);
  }

 private:
  Vec3d min_;
  double scale_ = 1;
  double max_cell_ = 0;
  int level_ = 0;
};

struct Leaf {
  NodeKey key;
  uint32_t begin = 0;  // first point, in the reordered batch
  uint32_t count = 0;
};

// The adjacency (Octree::Adjacent) of consecutive leaves [first, first + rows), as compressed
// rows, for passes that read each row several times without holding the whole tree's.
struct AdjacencyRows {
  uint32_t first = 0;
  std::vector<uint32_t> offsets = {0};  // row k is members[offsets[k], offsets[k + 1])
  std::vector<uint32_t> members;

  uint32_t rows() const { return static_cast<uint32_t>(offsets.size() - 1); }
  // REQUIRES: first <= leaf < first + rows().
  std::span<const uint32_t> Of(uint32_t leaf) const {
    const uint32_t k = leaf - first;
    return {members.data() + offsets[k], members.data() + offsets[k + 1]};
  }
};

class Octree {
 public:
  // Builds the tree over `points` and reorders them in place (all attributes) so that each
  // leaf's points are contiguous and leaves appear in Morton order (ascending
  // NodeKey::MortonBegin()); empty nodes are never created, so zero points give zero leaves.
  // Within a leaf, points are in a canonical order (by finest cell, then by their values), so the
  // order does not depend on the input's: a tile of the cloud gives the same leaves, point for
  // point, as the whole cloud there (BuildSubtree).
  // Deterministic: the result does not depend on the number of threads. Runs in parallel with
  // TBB. Memory besides the batch: the tree (16 bytes a leaf) and, while building, up to
  // 2.4 MB of scratch per thread. Time O(N * depth).
  // REQUIRES: points.size() < 2^32, finite positions, 0 <= options.max_depth <= kMaxOctreeDepth.
  static Octree Build(PointBatch& points, const OctreeOptions& options);
  // As above with a given root cube (refinement's shifted cube, tiles of a global tree).
  // Points should lie inside `root`; any outside are clamped into its boundary cells (CellOf).
  static Octree Build(PointBatch& points, const Cube& root, const OctreeOptions& options);
  // The subtree of node `start` of the tree over `root`: for the points of that node (a tile,
  // core/tiles), the leaves the whole cloud's tree has there, with their points in the same
  // order. REQUIRES: every point lies in `start`'s cell; the parent of `start` would hold more
  // than leaf_capacity points in the whole cloud (else `start` is not a node of its tree).
  static Octree BuildSubtree(PointBatch& points, const Cube& root, NodeKey start,
                             const OctreeOptions& options);

  // A tree over `root` holding exactly `leaves`: some of a tree's leaves (a tile's and those
  // beside it), whose Adjacent() is the whole tree's for every leaf whose adjacent leaves are all
  // among them. REQUIRES: leaves in Morton order, disjoint.
  static Octree FromLeaves(const Cube& root, std::vector<Leaf> leaves);

  const Cube& root() const { return root_; }
  std::span<const Leaf> leaves() const { return leaves_; }

  // Index of the leaf whose cell contains the cell `key` (a leaf at key's level or above), or -1
  // when that space is empty or subdivided further than key.
  // O(log leaves).
  int64_t FindLeafContaining(NodeKey key) const;

  // Face (6 directions) and edge (12 directions) neighbours of leaf `leaf` (docs/algorithms.md §1):
  // in each direction, the leaf at the same or a coarser level that contains the adjacent
  // cell at this leaf's level. Indices into leaves(), ascending, without duplicates.
  // Replaces the contents of `out`. Thread-safe (const). Searches start at `leaf`, so the cost is
  // logarithmic in the Morton distance to each neighbour, not in the number of leaves.
  void Neighbours(uint32_t leaf, std::vector<uint32_t>& out) const;

  // The symmetric adjacency: Neighbours(leaf) and the finer leaves b with leaf in Neighbours(b)
  // (a and b are adjacent when either is the other's neighbour). Ascending, without duplicates;
  // replaces the contents of `out`. Computed on demand, so a job holds no adjacency lists:
  // they would outweigh the tree (about 60 bytes a leaf against 16).
  void Adjacent(uint32_t leaf, std::vector<uint32_t>& out) const;
  // Adjacent() of the leaves [begin, end), replacing the contents of `rows`.
  // REQUIRES: begin <= end <= leaves().size().
  void AdjacentRange(uint32_t begin, uint32_t end, AdjacencyRows& rows) const;

 private:
  // The last leaf whose first max-depth code is <= code, or -1, by galloping search outward from
  // leaf `hint`: the cost is logarithmic in the distance from the hint.
  int64_t LastLeafAtOrBefore(uint64_t code, uint32_t hint) const;

  uint64_t FirstCode(size_t leaf) const { return leaves_[leaf].key.MortonBegin(); }
  int LevelOf(size_t leaf) const { return leaves_[leaf].key.level(); }

  Cube root_;
  std::vector<Leaf> leaves_;  // the only per-leaf array: a job may have millions
};

}  // namespace pcm

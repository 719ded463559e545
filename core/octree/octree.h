// The octree of ALGORITHMS.md §1, with nodes in flat arrays keyed by NodeKey.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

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

// The root cube, in double so cell boundaries are exact enough at any depth.
struct Cube {
  Vec3d min = Vec3d::Zero();
  double side = 1.0;

  // The cube of ALGORITHMS.md §1 around `box`; a box of zero extent gets side 1.
  static Cube Around(const Box3f& box, double margin);
  // Integer cell of p at `level`, clamped into [0, 2^level).
  Cell CellOf(const Vec3f& p, int level) const;
  // Side of a cell at `level`.
  double CellSide(int level) const;
  // Lower corner of a node.
  Vec3d NodeMin(NodeKey key) const;
};

struct Leaf {
  NodeKey key;
  uint32_t begin = 0;  // first point, in the reordered batch
  uint32_t count = 0;
};

class Octree {
 public:
  // Builds the tree over `points` and reorders them in place (all attributes) so that each
  // leaf's points are contiguous and leaves appear in Morton (key) order. Deterministic: the
  // result does not depend on the number of threads. REQUIRES: points.size() < 2^32.
  static Octree Build(PointBatch& points, const OctreeOptions& options);
  // As above with a given root cube (refinement's shifted cube, tiles of a global tree).
  // REQUIRES: every point lies inside `root`.
  static Octree Build(PointBatch& points, const Cube& root, const OctreeOptions& options);

  const Cube& root() const { return root_; }
  std::span<const Leaf> leaves() const { return leaves_; }

  // Index of the leaf whose cell contains the cell `key` (a leaf at key's level or above), or -1
  // when that space is empty or subdivided further than key.
  int64_t FindLeafContaining(NodeKey key) const;

  // Face (6 directions) and edge (12 directions) neighbours of leaf `leaf` (ALGORITHMS.md §1):
  // in each direction, the leaf at the same or a coarser level that contains the adjacent
  // cell at this leaf's level. Indices into leaves(), ascending, without duplicates.
  void Neighbours(uint32_t leaf, std::vector<uint32_t>& out) const;

 private:
  Cube root_;
  std::vector<Leaf> leaves_;
  std::vector<uint64_t> leaf_first_codes_;  // leaves' first max-depth codes, for binary search
};

// The symmetric leaf adjacency: a and b are adjacent when either is the other's neighbour.
// Compressed rows: neighbours of leaf i are targets[offsets[i] .. offsets[i+1]), ascending.
struct LeafAdjacency {
  std::vector<uint64_t> offsets;
  std::vector<uint32_t> targets;
  std::span<const uint32_t> Of(uint32_t leaf) const {
    return {targets.data() + offsets[leaf], targets.data() + offsets[leaf + 1]};
  }
};

// Builds the adjacency in parallel with TBB; deterministic.
LeafAdjacency BuildLeafAdjacency(const Octree& octree);

}  // namespace pcm

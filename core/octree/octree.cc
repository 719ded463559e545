#include "core/octree/octree.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <string>

#include "core/octree/octree_build.h"

namespace pcm {

Status ValidateOctreeOptions(const OctreeOptions& options) {
  if (options.leaf_capacity < 1) {
    return InvalidArgumentError("leaf capacity " + std::to_string(options.leaf_capacity) +
                                " must be at least 1");
  }
  if (options.max_depth < 1 || options.max_depth > kMaxOctreeDepth) {
    return InvalidArgumentError("octree depth " + std::to_string(options.max_depth) +
                                " must be in [1, " + std::to_string(kMaxOctreeDepth) + "]");
  }
  return Status::Ok();
}

Cube Cube::Around(const Box3f& box, double margin) {
  if (box.IsEmpty()) return Cube{};
  const Vec3d lo = box.min.cast<double>();
  const Vec3d hi = box.max.cast<double>();
  const Vec3d centre = 0.5 * (lo + hi);
  const double extent = (hi - lo).maxCoeff();
  Cube cube;
  cube.side = extent > 0.0 ? extent * (1.0 + 2.0 * margin)
                           : std::max(1.0, std::ldexp(centre.cwiseAbs().maxCoeff(), -20));
  cube.min = centre - Vec3d::Constant(0.5 * cube.side);
  return cube;
}

Cell Cube::CellOf(const Vec3f& p, int level) const { return LevelCells(*this, level).CellOf(p); }

LevelCells::LevelCells(const Cube& cube, int level)
    : min_(cube.min),
      scale_(std::ldexp(1.0 / cube.side, level)),
      max_cell_(static_cast<double>((1u << level) - 1)),
      level_(level) {
  assert(level >= 0 && level <= kMaxOctreeDepth);
}

double Cube::CellSide(int level) const { return std::ldexp(side, -level); }

Vec3d Cube::NodeMin(NodeKey key) const {
  const Cell c = key.cell();
  return min + CellSide(key.level()) * Vec3d(c.x, c.y, c.z);
}

Octree Octree::Build(PointBatch& points, const OctreeOptions& options) {
  return Build(points, Cube::Around(BoundingBox(points.positions()), options.margin), options);
}

Octree Octree::Build(PointBatch& points, const Cube& root, const OctreeOptions& options) {
  return BuildSubtree(points, root, NodeKey(), options);
}

Octree Octree::BuildSubtree(PointBatch& points, const Cube& root, NodeKey start,
                            const OctreeOptions& options) {
  Octree tree;
  tree.root_ = root;
  tree.leaves_ = octree_internal::BuildLeaves(points, root, start, options);
  return tree;
}

Octree Octree::FromLeaves(const Cube& root, std::vector<Leaf> leaves) {
  Octree tree;
  tree.root_ = root;
  tree.leaves_ = std::move(leaves);
  return tree;
}

int64_t Octree::FindLeafContaining(NodeKey key) const {
  const uint64_t code = key.MortonBegin();
  const auto it =
      std::upper_bound(leaves_.begin(), leaves_.end(), code,
                       [](uint64_t c, const Leaf& l) { return c < l.key.MortonBegin(); });
  if (it == leaves_.begin()) return -1;
  const auto i = static_cast<int64_t>(it - leaves_.begin()) - 1;
  const NodeKey leaf = leaves_[i].key;
  return leaf.level() <= key.level() && code < leaf.MortonEnd() ? i : -1;
}

int64_t Octree::LastLeafAtOrBefore(uint64_t code, uint32_t hint) const {
  // Bracket the answer in [lo, hi) by doubling steps away from the hint, then binary search.
  auto codes = [this](int64_t i) { return FirstCode(static_cast<size_t>(i)); };
  const auto n = static_cast<int64_t>(leaves_.size());
  int64_t lo;  // codes(lo) <= code, or lo == -1
  int64_t hi;  // codes(hi) > code, or hi == n
  if (codes(hint) <= code) {
    lo = hint;
    hi = hint + 1;
    for (int64_t step = 1; hi < n && codes(hi) <= code; step *= 2) {
      lo = hi;
      hi = std::min(n, hi + step);
    }
  } else {
    hi = hint;
    lo = int64_t{hint} - 1;
    for (int64_t step = 1; lo >= 0 && codes(lo) > code; step *= 2) {
      hi = lo;
      lo = std::max<int64_t>(-1, lo - step);
    }
  }
  // Branch-free: the last i in (lo, hi) with codes(i) <= code, else lo.
  int64_t len = hi - lo - 1;
  while (len > 0) {
    const int64_t half = len / 2;
    const bool right = codes(lo + 1 + half) <= code;
    lo = right ? lo + 1 + half : lo;
    len = right ? len - half - 1 : half;
  }
  return lo;
}

namespace {

// The first max-depth codes of the 6 face- and 12 edge-adjacent cells of `key` at its level that
// lie inside the root; returns how many.
int AdjacentCellCodes(NodeKey key, std::array<uint64_t, 18>& codes) {
  const int level = key.level();
  const Cell c = key.cell();
  const uint32_t last = (1u << level) - 1;
  const int shift = 3 * (kMaxOctreeDepth - level);
  // Per axis, the code shares of coordinates c - 1, c, c + 1, and whether each is inside.
  auto shares = [&](uint32_t v, int axis_shift, std::array<uint64_t, 3>& share,
                    std::array<bool, 3>& inside) {
    for (int k = 0; k < 3; ++k) {
      inside[k] = (k != 0 || v > 0) && (k != 2 || v < last);
      share[k] = inside[k] ? (MortonSpread3(v + k - 1) << axis_shift) << shift : 0;
    }
  };
  std::array<uint64_t, 3> sx, sy, sz;
  std::array<bool, 3> ix, iy, iz;
  shares(c.x, 2, sx, ix);
  shares(c.y, 1, sy, iy);
  shares(c.z, 0, sz, iz);
  int count = 0;
  for (int dx = 0; dx < 3; ++dx) {
    for (int dy = 0; dy < 3; ++dy) {
      for (int dz = 0; dz < 3; ++dz) {
        const int nonzero = (dx != 1) + (dy != 1) + (dz != 1);
        if (nonzero == 0 || nonzero == 3) continue;  // self and the 8 vertex directions
        if (ix[dx] && iy[dy] && iz[dz]) codes[count++] = sx[dx] | sy[dy] | sz[dz];
      }
    }
  }
  return count;
}

}  // namespace

void Octree::Neighbours(uint32_t leaf, std::vector<uint32_t>& out) const {
  out.clear();
  const int level = LevelOf(leaf);
  std::array<uint64_t, 18> codes;
  const int code_count = AdjacentCellCodes(leaves_[leaf].key, codes);
  // Code intervals learnt so far: found leaves' and empty gaps between leaves. A cell whose
  // first code lies inside one needs no search (a cell in a gap has no neighbour leaf either).
  std::array<uint64_t, 18> known_begin, known_size;
  int known_count = 0;
  std::array<uint32_t, 18> found;
  int found_count = 0;
  for (int c = 0; c < code_count; ++c) {
    const uint64_t code = codes[c];
    bool known = false;
    for (int f = 0; f < known_count; ++f) known |= code - known_begin[f] < known_size[f];
    if (known) continue;
    const int64_t i = LastLeafAtOrBefore(code, leaf);
    const uint64_t begin = i >= 0 ? FirstCode(i) : 0;
    const int leaf_level = i >= 0 ? LevelOf(i) : 0;
    const uint64_t end = i >= 0 ? begin + (uint64_t{1} << (3 * (kMaxOctreeDepth - leaf_level))) : 0;
    if (code >= end) {
      // [end, next leaf's first code) holds no points.
      const auto next = static_cast<size_t>(i + 1);
      known_begin[known_count] = end;
      known_size[known_count++] = (next < leaves_.size() ? FirstCode(next) : ~uint64_t{0}) - end;
    } else if (leaf_level <= level) {
      known_begin[known_count] = begin;
      known_size[known_count++] = end - begin;
      found[found_count++] = static_cast<uint32_t>(i);
    }
    // Else leaf i is finer and inside the cell: the cell is subdivided, no neighbour.
  }
  // Distinct by construction: a found leaf's interval excludes the codes searched after it.
  std::sort(found.begin(), found.begin() + found_count);
  out.assign(found.begin(), found.begin() + found_count);
}

namespace {

// Whether finer leaf `b` has coarser leaf `a` among its Neighbours: some face or edge direction
// d (one or two nonzero components) takes b's cell into a's cell.
bool NeighbourOfFiner(NodeKey b, int a_level, const Cell& ac) {
  const int shift = b.level() - a_level;
  const Cell bc = b.cell();
  const std::array<int64_t, 3> bv = {bc.x, bc.y, bc.z}, av = {ac.x, ac.y, ac.z};
  std::array<std::array<bool, 3>, 3> allowed;  // [axis][d + 1]
  for (int k = 0; k < 3; ++k) {
    const int64_t lo = av[k] << shift, hi = (av[k] + 1) << shift;
    for (int d = -1; d <= 1; ++d) allowed[k][d + 1] = bv[k] + d >= lo && bv[k] + d < hi;
  }
  for (int dx = 0; dx < 3; ++dx) {
    for (int dy = 0; dy < 3; ++dy) {
      for (int dz = 0; dz < 3; ++dz) {
        const int nonzero = (dx != 1) + (dy != 1) + (dz != 1);
        if (nonzero == 0 || nonzero == 3) continue;
        if (allowed[0][dx] && allowed[1][dy] && allowed[2][dz]) return true;
      }
    }
  }
  return false;
}

}  // namespace

void Octree::Adjacent(uint32_t leaf, std::vector<uint32_t>& out) const {
  out.clear();
  const int level = LevelOf(leaf);
  const NodeKey key = leaves_[leaf].key;
  std::array<uint64_t, 18> codes;
  const int code_count = AdjacentCellCodes(key, codes);
  // In ascending order each search starts from the previous answer, a short gallop away.
  std::sort(codes.begin(), codes.begin() + code_count);
  const Cell cell = key.cell();
  const uint64_t cell_codes = uint64_t{1} << (3 * (kMaxOctreeDepth - level));
  uint32_t hint = leaf;
  // What earlier searches showed, so that later cells need none: codes below `covered_end` lie
  // in the coarser leaf found last; no leaf lies in [empty_begin, empty_end).
  uint64_t covered_end = 0, empty_begin = 0, empty_end = 0;
  for (int c = 0; c < code_count; ++c) {
    const uint64_t code = codes[c];
    if (code < covered_end) continue;
    if (code >= empty_begin && code + cell_codes <= empty_end) continue;
    const int64_t i = LastLeafAtOrBefore(code, hint);
    hint = static_cast<uint32_t>(std::max<int64_t>(i, 0));
    const uint64_t end =
        i >= 0 ? FirstCode(i) + (uint64_t{1} << (3 * (kMaxOctreeDepth - LevelOf(i)))) : 0;
    if (i >= 0 && LevelOf(i) <= level && code < end) {
      // A leaf at this level or coarser covers the adjacent cell.
      out.push_back(static_cast<uint32_t>(i));
      covered_end = end;
      continue;
    }
    if (code >= end) {  // between leaves i and i + 1 there are none
      empty_begin = end;
      empty_end = static_cast<size_t>(i + 1) < leaves_.size() ? FirstCode(i + 1) : ~uint64_t{0};
    }
    // The leaves inside the adjacent cell, when it is subdivided: finer ones starting in
    // [code, code + cell_codes). A finer leaf holding `code` starts at it.
    size_t j = i >= 0 && FirstCode(i) >= code ? static_cast<size_t>(i) : static_cast<size_t>(i + 1);
    for (; j < leaves_.size() && FirstCode(j) < code + cell_codes; ++j) {
      if (NeighbourOfFiner(leaves_[j].key, level, cell)) out.push_back(static_cast<uint32_t>(j));
    }
  }
  // A coarser leaf can cover several adjacent cells.
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

void Octree::AdjacentRange(uint32_t begin, uint32_t end, AdjacencyRows& rows) const {
  rows.first = begin;
  rows.offsets.assign(1, 0);
  rows.members.clear();
  std::vector<uint32_t> row;
  for (uint32_t leaf = begin; leaf < end; ++leaf) {
    Adjacent(leaf, row);
    rows.members.insert(rows.members.end(), row.begin(), row.end());
    rows.offsets.push_back(static_cast<uint32_t>(rows.members.size()));
  }
}

}  // namespace pcm

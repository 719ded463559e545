#include "core/simplify/tile_halo.h"

#include <utility>

namespace pcm::simplify_internal {
namespace {

// The lower corner and side of a node in finest cells.
struct NodeSpan {
  std::array<uint64_t, 3> lo;
  uint64_t side;
};
NodeSpan SpanOf(NodeKey key) {
  const Cell c = key.cell();
  const int shift = kMaxOctreeDepth - key.level();
  return {{uint64_t{c.x} << shift, uint64_t{c.y} << shift, uint64_t{c.z} << shift},
          uint64_t{1} << shift};
}
// Whether two nodes' closed cubes meet (share a face, an edge or a corner, or overlap).
bool Touches(NodeKey a, NodeKey b) {
  const NodeSpan p = SpanOf(a), q = SpanOf(b);
  for (int k = 0; k < 3; ++k) {
    if (p.lo[k] > q.lo[k] + q.side || q.lo[k] > p.lo[k] + p.side) return false;
  }
  return true;
}

// The tiles other than `t` whose cubes meet t's: those holding or inside the 26 cells around it
// at its level.
std::vector<uint32_t> TilesAround(const TileIndex& tiles, size_t t) {
  const NodeKey key = tiles[t];
  const int level = key.level();
  const Cell cell = key.cell();
  const int64_t cells = int64_t{1} << level;
  std::vector<uint32_t> around;
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        const int64_t x = int64_t{cell.x} + dx, y = int64_t{cell.y} + dy, z = int64_t{cell.z} + dz;
        if ((dx | dy | dz) == 0 || x < 0 || y < 0 || z < 0 || x >= cells || y >= cells ||
            z >= cells) {
          continue;
        }
        const NodeKey next = NodeKey::FromCell(
            level,
            Cell{static_cast<uint32_t>(x), static_cast<uint32_t>(y), static_cast<uint32_t>(z)});
        size_t u = tiles.FirstAtOrAfter(next.MortonBegin());
        if (u < tiles.size() && tiles[u].MortonBegin() == next.MortonBegin() &&
            tiles[u].Contains(next)) {
          around.push_back(static_cast<uint32_t>(u));  // a tile at next's level or coarser
          continue;
        }
        if (u > 0 && tiles[u - 1].Contains(next)) {
          around.push_back(static_cast<uint32_t>(u - 1));
          continue;
        }
        for (; u < tiles.size() && tiles[u].MortonBegin() < next.MortonEnd(); ++u) {
          if (Touches(key, tiles[u])) around.push_back(static_cast<uint32_t>(u));
        }
      }
    }
  }
  std::sort(around.begin(), around.end());
  around.erase(std::unique(around.begin(), around.end()), around.end());
  return around;
}

}  // namespace

uint32_t LeafIndexOf(std::span<const Leaf> leaves, NodeKey key) {
  const uint64_t code = key.MortonBegin();
  const auto it = std::partition_point(leaves.begin(), leaves.end(),
                                       [&](const Leaf& l) { return l.key.MortonBegin() < code; });
  assert(it != leaves.end() && it->key == key);
  return static_cast<uint32_t>(it - leaves.begin());
}

std::vector<Leaf> LeavesOnFaces(NodeKey tile, std::span<const Leaf> leaves) {
  const NodeSpan outer = SpanOf(tile);
  std::vector<Leaf> on_faces;
  for (const Leaf& leaf : leaves) {
    const NodeSpan inner = SpanOf(leaf.key);
    for (int k = 0; k < 3; ++k) {
      if (inner.lo[k] == outer.lo[k] || inner.lo[k] + inner.side == outer.lo[k] + outer.side) {
        on_faces.push_back(leaf);
        break;
      }
    }
  }
  return on_faces;
}

Result<TileWithHalo> GatherHalo(const TileKeeper& keeper, const TileIndex& tiles,
                                const std::vector<std::vector<Leaf>>& on_faces, size_t t,
                                const SortedTile& own, const Cube& root) {
  const NodeKey own_key = tiles[t];
  struct Part {
    std::vector<Leaf> leaves;  // begin: into points
    std::vector<Vec3f> points;
  };
  std::vector<Part> parts;
  std::vector<std::pair<size_t, size_t>> halo;  // (part, leaf in part)
  for (const uint32_t u : TilesAround(tiles, t)) {
    Part part;
    for (const Leaf& leaf : on_faces[u]) {
      if (Touches(leaf.key, own_key)) part.leaves.push_back(leaf);
    }
    PCM_ASSIGN_OR_RETURN(part.points, keeper.PointsOf(u, part.leaves));
    uint32_t at = 0;
    for (size_t i = 0; i < part.leaves.size(); ++i) {
      part.leaves[i].begin = at;
      at += part.leaves[i].count;
      halo.emplace_back(parts.size(), i);
    }
    parts.push_back(std::move(part));
  }
  auto leaf_of = [&](const std::pair<size_t, size_t>& h) -> const Leaf& {
    return parts[h.first].leaves[h.second];
  };
  std::sort(halo.begin(), halo.end(), [&](const auto& a, const auto& b) {
    return leaf_of(a).key.MortonBegin() < leaf_of(b).key.MortonBegin();
  });
  const uint64_t own_code = own_key.MortonBegin();
  const size_t before =
      std::partition_point(halo.begin(), halo.end(),
                           [&](const auto& h) { return leaf_of(h).key.MortonBegin() < own_code; }) -
      halo.begin();
  TileWithHalo out;
  size_t total = own.points.size();
  for (const auto& h : halo) total += leaf_of(h).count;
  out.points.Resize(total);
  std::vector<Leaf> leaves;
  leaves.reserve(own.leaves().size() + halo.size());
  uint32_t at = 0;
  auto add = [&](const Vec3f* points, const Leaf& leaf) {
    std::copy(points, points + leaf.count, out.points.positions().begin() + at);
    leaves.push_back({leaf.key, at, leaf.count});
    at += leaf.count;
  };
  auto add_halo = [&](const std::pair<size_t, size_t>& h) {
    add(parts[h.first].points.data() + leaf_of(h).begin, leaf_of(h));
  };
  for (size_t h = 0; h < before; ++h) add_halo(halo[h]);
  out.own_begin = static_cast<uint32_t>(leaves.size());
  for (const Leaf& leaf : own.leaves()) add(own.points.positions().data() + leaf.begin, leaf);
  out.own_end = static_cast<uint32_t>(leaves.size());
  for (size_t h = before; h < halo.size(); ++h) add_halo(halo[h]);
  out.tree = Octree::FromLeaves(root, std::move(leaves));
  return out;
}

}  // namespace pcm::simplify_internal

// Neighbours and Adjacent against brute force (docs/algorithms.md §1).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <set>
#include <vector>

#include "core/octree/octree.h"
#include "tests/octree/clouds.h"

namespace pcm {
namespace {

// The 6 face and 12 edge neighbour cells of `key` at its level that lie inside the root.
std::vector<NodeKey> AdjacentCells(NodeKey key) {
  std::vector<NodeKey> cells;
  const int level = key.level();
  const Cell c = key.cell();
  const int64_t size = int64_t{1} << level;
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        const int nonzero = (dx != 0) + (dy != 0) + (dz != 0);
        if (nonzero != 1 && nonzero != 2) continue;
        const int64_t x = c.x + dx, y = c.y + dy, z = c.z + dz;
        if (std::min({x, y, z}) < 0 || std::max({x, y, z}) >= size) continue;
        cells.push_back(NodeKey::FromCell(
            level,
            Cell{static_cast<uint32_t>(x), static_cast<uint32_t>(y), static_cast<uint32_t>(z)}));
      }
    }
  }
  return cells;
}

// Brute force: B is a neighbour of A iff B is no finer than A and B's cell contains one of A's
// face/edge-adjacent cells at A's level.
std::vector<std::vector<uint32_t>> BruteForceNeighbours(const Octree& tree) {
  const std::span<const Leaf> leaves = tree.leaves();
  std::vector<std::vector<uint32_t>> result(leaves.size());
  for (size_t a = 0; a < leaves.size(); ++a) {
    const std::vector<NodeKey> cells = AdjacentCells(leaves[a].key);
    for (size_t b = 0; b < leaves.size(); ++b) {
      if (b == a || leaves[b].key.level() > leaves[a].key.level()) continue;
      for (const NodeKey cell : cells) {
        if (leaves[b].key.Contains(cell)) {
          result[a].push_back(static_cast<uint32_t>(b));
          break;
        }
      }
    }
  }
  return result;
}

std::vector<std::vector<uint32_t>> Symmetrise(const std::vector<std::vector<uint32_t>>& directed) {
  std::vector<std::set<uint32_t>> sets(directed.size());
  for (size_t a = 0; a < directed.size(); ++a) {
    for (const uint32_t b : directed[a]) {
      sets[a].insert(b);
      sets[b].insert(static_cast<uint32_t>(a));
    }
  }
  std::vector<std::vector<uint32_t>> rows;
  for (const auto& s : sets) rows.emplace_back(s.begin(), s.end());
  return rows;
}

void ExpectAdjacencyEquals(const Octree& tree, const std::vector<std::vector<uint32_t>>& rows) {
  ASSERT_EQ(tree.leaves().size(), rows.size());
  std::vector<uint32_t> row;
  for (size_t a = 0; a < rows.size(); ++a) {
    tree.Adjacent(static_cast<uint32_t>(a), row);
    ASSERT_EQ(row, rows[a]) << "row " << a;
  }
  // The same rows in compressed form, over a range that starts and ends inside the tree.
  const auto begin = static_cast<uint32_t>(rows.size() / 3);
  const auto end = static_cast<uint32_t>(std::min<size_t>(rows.size(), begin + 40));
  AdjacencyRows range;
  tree.AdjacentRange(begin, end, range);
  ASSERT_EQ(range.rows(), end - begin);
  for (uint32_t a = begin; a < end; ++a) {
    const auto of = range.Of(a);
    ASSERT_EQ(std::vector<uint32_t>(of.begin(), of.end()), rows[a]) << "range row " << a;
  }
}

// A cloud whose leaves span many levels: a sphere, a plane and a tight cluster.
PointBatch MixedCloud(uint64_t seed) {
  PointBatch points = testing::UniformSphere(2000, seed);
  const PointBatch plane = testing::UniformCube(1500, seed + 100);
  for (const Vec3f& p : plane.positions()) points.Append(Vec3f(p.x(), p.y(), 0.3f));
  const PointBatch cluster = testing::UniformCube(400, seed + 200, 0.5f, 0.5001f);
  points.AppendAll(cluster);
  return points;
}

struct Case {
  const char* shape;
  uint64_t seed;
  int capacity;
};

PointBatch MakeCloud(const Case& c) {
  const std::string shape = c.shape;
  if (shape == "cube") return testing::UniformCube(3000, c.seed);
  if (shape == "sphere") return testing::UniformSphere(4000, c.seed);
  return MixedCloud(c.seed);
}

TEST(AdjacencyTest, NeighboursAndAdjacencyMatchBruteForce) {
  const std::vector<Case> cases = {
      {"cube", 1, 8},   {"cube", 2, 3},    {"cube", 3, 20}, {"sphere", 4, 8},
      {"sphere", 5, 2}, {"sphere", 6, 20}, {"mixed", 7, 8}, {"mixed", 8, 4},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(::testing::Message()
                 << c.shape << " seed " << c.seed << " capacity " << c.capacity);
    PointBatch points = MakeCloud(c);
    const Octree tree = Octree::Build(points, OctreeOptions{.leaf_capacity = c.capacity});
    ASSERT_GT(tree.leaves().size(), 50u);
    const auto expected = BruteForceNeighbours(tree);
    std::vector<uint32_t> neighbours;
    size_t coarser = 0;
    for (size_t a = 0; a < tree.leaves().size(); ++a) {
      tree.Neighbours(static_cast<uint32_t>(a), neighbours);
      ASSERT_EQ(neighbours, expected[a]) << "leaf " << a;
      for (const uint32_t b : neighbours) {
        coarser += tree.leaves()[b].key.level() < tree.leaves()[a].key.level();
      }
    }
    if (std::string(c.shape) != "cube") {
      EXPECT_GT(coarser, 0u) << "no level changes exercised";
    }
    ExpectAdjacencyEquals(tree, Symmetrise(expected));
  }
}

TEST(AdjacencyTest, SingleLeafTreeHasNoAdjacency) {
  PointBatch one;
  one.Append(Vec3f(1, 1, 1));
  const Octree tree = Octree::Build(one, OctreeOptions{});
  ASSERT_EQ(tree.leaves().size(), 1u);
  std::vector<uint32_t> row = {7};
  tree.Adjacent(0, row);
  EXPECT_TRUE(row.empty());
}

TEST(AdjacencyTest, LargeTreeAdjacencyIsTheSymmetricClosureOfNeighbours) {
  constexpr uint64_t kSeed = 31;
  SCOPED_TRACE(::testing::Message() << "seed " << kSeed);
  PointBatch points = testing::UniformSphere(300000, kSeed);
  PointBatch cluster = testing::UniformCube(20000, kSeed + 1, 0.2f, 0.2002f);
  points.AppendAll(cluster);
  const Octree tree = Octree::Build(points, OctreeOptions{});
  const size_t n = tree.leaves().size();
  // Brute force is quadratic at this size: compare with the closure of the tested Neighbours.
  std::vector<std::vector<uint32_t>> directed(n);
  for (size_t a = 0; a < n; ++a) tree.Neighbours(static_cast<uint32_t>(a), directed[a]);
  ExpectAdjacencyEquals(tree, Symmetrise(directed));
}

}  // namespace
}  // namespace pcm

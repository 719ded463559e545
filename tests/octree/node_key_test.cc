#include "core/octree/node_key.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace pcm {
namespace {

// Reference interleave, one bit at a time: octant bits (x, y, z) from high to low.
uint64_t ReferencePath(int level, Cell c) {
  uint64_t path = 0;
  for (int bit = level - 1; bit >= 0; --bit) {
    path = path << 3 | uint64_t{(c.x >> bit) & 1} << 2 | uint64_t{(c.y >> bit) & 1} << 1 |
           uint64_t{(c.z >> bit) & 1};
  }
  return path;
}

Cell RandomCell(std::mt19937_64& rng, int level) {
  const uint64_t mask = (uint64_t{1} << level) - 1;
  return Cell{static_cast<uint32_t>(rng() & mask), static_cast<uint32_t>(rng() & mask),
              static_cast<uint32_t>(rng() & mask)};
}

TEST(NodeKeyTest, RootIsOne) {
  const NodeKey root;
  EXPECT_EQ(root.value(), 1u);
  EXPECT_EQ(root.level(), 0);
  EXPECT_EQ(root.path(), 0u);
  EXPECT_EQ(root.cell(), Cell{});
  EXPECT_EQ(NodeKey::FromCell(0, Cell{}), root);
  EXPECT_EQ(root.MortonBegin(), 0u);
  EXPECT_EQ(root.MortonEnd(), uint64_t{1} << (3 * kMaxOctreeDepth));
}

TEST(NodeKeyTest, FromCellAndCellRoundTripAtEveryLevel) {
  constexpr uint64_t kSeed = 11;
  SCOPED_TRACE(::testing::Message() << "seed " << kSeed);
  std::mt19937_64 rng(kSeed);
  for (int level = 0; level <= kMaxOctreeDepth; ++level) {
    SCOPED_TRACE(::testing::Message() << "level " << level);
    const uint32_t last = static_cast<uint32_t>((uint64_t{1} << level) - 1);
    std::vector<Cell> cells = {Cell{}, Cell{last, last, last}, Cell{last, 0, 0}, Cell{0, last, 0},
                               Cell{0, 0, last}};
    for (int i = 0; i < 2000; ++i) cells.push_back(RandomCell(rng, level));
    for (const Cell& c : cells) {
      const NodeKey key = NodeKey::FromCell(level, c);
      ASSERT_EQ(key.level(), level);
      ASSERT_EQ(key.path(), ReferencePath(level, c));
      ASSERT_EQ(key.value(), (uint64_t{1} << (3 * level)) | ReferencePath(level, c));
      ASSERT_EQ(key.cell(), c);
      ASSERT_EQ(NodeKey::FromValue(key.value()), key);
    }
  }
}

TEST(NodeKeyTest, ParentChildAndOctant) {
  constexpr uint64_t kSeed = 12;
  SCOPED_TRACE(::testing::Message() << "seed " << kSeed);
  std::mt19937_64 rng(kSeed);
  for (int level = 0; level < kMaxOctreeDepth; ++level) {
    for (int i = 0; i < 200; ++i) {
      const Cell c = RandomCell(rng, level);
      const NodeKey key = NodeKey::FromCell(level, c);
      for (int o = 0; o < 8; ++o) {
        const NodeKey child = key.Child(o);
        ASSERT_EQ(child.level(), level + 1);
        ASSERT_EQ(child.Octant(), o);
        ASSERT_EQ(child.Parent(), key);
        ASSERT_EQ(child.AncestorAt(level), key);
        const Cell cc = child.cell();
        ASSERT_EQ(cc,
                  (Cell{2 * c.x + ((o >> 2) & 1), 2 * c.y + ((o >> 1) & 1), 2 * c.z + (o & 1)}));
      }
    }
  }
}

TEST(NodeKeyTest, ContainsDescendantsOnly) {
  const NodeKey a = NodeKey::FromCell(3, Cell{5, 2, 7});
  const NodeKey sibling = NodeKey::FromCell(3, Cell{4, 2, 7});
  NodeKey deep = a;
  for (int i = 0; i < 10; ++i) deep = deep.Child(i % 8);
  EXPECT_TRUE(a.Contains(a));
  EXPECT_TRUE(a.Contains(a.Child(3)));
  EXPECT_TRUE(a.Contains(deep));
  EXPECT_TRUE(NodeKey().Contains(deep));
  EXPECT_FALSE(a.Contains(a.Parent()));
  EXPECT_FALSE(a.Contains(sibling));
  EXPECT_FALSE(a.Contains(sibling.Child(0)));
  EXPECT_FALSE(deep.Contains(a));
  EXPECT_EQ(deep.AncestorAt(3), a);
  EXPECT_EQ(deep.AncestorAt(0), NodeKey());
  // Containment matches the Morton intervals.
  EXPECT_GE(deep.MortonBegin(), a.MortonBegin());
  EXPECT_LE(deep.MortonEnd(), a.MortonEnd());
  EXPECT_TRUE(sibling.MortonEnd() <= a.MortonBegin() || a.MortonEnd() <= sibling.MortonBegin());
}

TEST(NodeKeyTest, KeysOfOneLevelSortInMortonOrder) {
  constexpr uint64_t kSeed = 13;
  SCOPED_TRACE(::testing::Message() << "seed " << kSeed);
  std::mt19937_64 rng(kSeed);
  for (int level : {1, 2, 5, 13, kMaxOctreeDepth}) {
    std::vector<Cell> cells;
    for (int i = 0; i < 3000; ++i) cells.push_back(RandomCell(rng, level));
    std::vector<NodeKey> keys;
    for (const Cell& c : cells) keys.push_back(NodeKey::FromCell(level, c));
    std::sort(keys.begin(), keys.end());
    std::sort(cells.begin(), cells.end(), [&](const Cell& a, const Cell& b) {
      return ReferencePath(level, a) < ReferencePath(level, b);
    });
    for (size_t i = 0; i < keys.size(); ++i) {
      ASSERT_EQ(keys[i].path(), ReferencePath(level, cells[i])) << "level " << level;
    }
  }
}

TEST(NodeKeyTest, MortonIntervalsOrderNodesOfDifferentLevelsDepthFirst) {
  // Depth-first (pre-order) traversal of a small tree visits disjoint nodes in MortonBegin order.
  std::vector<NodeKey> leaves;
  const NodeKey a = NodeKey().Child(0);
  leaves.push_back(a.Child(0).Child(7));
  leaves.push_back(a.Child(5));
  leaves.push_back(NodeKey().Child(1));
  leaves.push_back(NodeKey().Child(6).Child(2).Child(1).Child(0));
  leaves.push_back(NodeKey().Child(7));
  for (size_t i = 1; i < leaves.size(); ++i) {
    EXPECT_LE(leaves[i - 1].MortonEnd(), leaves[i].MortonBegin()) << i;
  }
  const NodeKey deepest = NodeKey::FromCell(kMaxOctreeDepth, Cell{1, 2, 3});
  EXPECT_EQ(deepest.MortonBegin(), deepest.path());
  EXPECT_EQ(deepest.MortonEnd(), deepest.path() + 1);
}

}  // namespace
}  // namespace pcm

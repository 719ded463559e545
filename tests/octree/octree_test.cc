#include "core/octree/octree.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <random>
#include <vector>

#include "core/geometry/box.h"
#include "tests/octree/clouds.h"

namespace pcm {
namespace {

// Checks the invariants of a built tree against its (reordered) points.
void ExpectValidTree(const Octree& tree, const PointBatch& points, const OctreeOptions& options) {
  const std::span<const Leaf> leaves = tree.leaves();
  const auto capacity = static_cast<uint32_t>(options.leaf_capacity);
  uint32_t next_begin = 0;
  for (size_t i = 0; i < leaves.size(); ++i) {
    const Leaf& leaf = leaves[i];
    const int level = leaf.key.level();
    ASSERT_EQ(leaf.begin, next_begin) << "leaf " << i << ": ranges must tile [0, N) in order";
    ASSERT_GT(leaf.count, 0u) << "leaf " << i << " is empty";
    next_begin = leaf.begin + leaf.count;
    ASSERT_LE(level, options.max_depth) << "leaf " << i;
    if (level < options.max_depth) {
      ASSERT_LE(leaf.count, capacity) << "leaf " << i;
    }
    if (i > 0) {
      ASSERT_LE(leaves[i - 1].key.MortonEnd(), leaf.key.MortonBegin()) << "leaf " << i;
    }
    const Cell cell = leaf.key.cell();
    for (uint32_t p = leaf.begin; p < leaf.begin + leaf.count; ++p) {
      ASSERT_EQ(tree.root().CellOf(points.positions()[p], level), cell)
          << "point " << p << " of leaf " << i << " lies outside its cell";
    }
  }
  ASSERT_EQ(next_begin, points.size());

  // Minimality: the parent of every leaf held more than leaf_capacity points. The leaves inside
  // the parent are a contiguous run in Morton order.
  auto first_at_or_after = [&](uint64_t code) {
    return std::partition_point(leaves.begin(), leaves.end(),
                                [&](const Leaf& l) { return l.key.MortonBegin() < code; });
  };
  for (size_t i = 0; i < leaves.size(); ++i) {
    if (leaves[i].key.level() == 0) continue;
    const NodeKey parent = leaves[i].key.Parent();
    const auto first = first_at_or_after(parent.MortonBegin());
    const auto last = first_at_or_after(parent.MortonEnd());
    ASSERT_LT(first, last);
    const uint32_t held = (last - 1)->begin + (last - 1)->count - first->begin;
    ASSERT_GT(held, capacity) << "leaf " << i << ": its parent should not have been split";
  }
}

TEST(CubeTest, AroundCentresAndGrowsTheBox) {
  Box3f box;
  box.Extend(Vec3f(-1, 0, 2));
  box.Extend(Vec3f(3, 1, 2.5f));
  const Cube cube = Cube::Around(box, 0.01);
  EXPECT_DOUBLE_EQ(cube.side, 4.0 * 1.02);
  EXPECT_NEAR(cube.min.x() + cube.side / 2, 1.0, 1e-12);
  EXPECT_NEAR(cube.min.y() + cube.side / 2, 0.5, 1e-12);
  EXPECT_NEAR(cube.min.z() + cube.side / 2, 2.25, 1e-12);
  EXPECT_DOUBLE_EQ(cube.CellSide(2), cube.side / 4);
  const Vec3d node_min = cube.NodeMin(NodeKey::FromCell(2, Cell{1, 2, 3}));
  EXPECT_NEAR((node_min - (cube.min + cube.side / 4 * Vec3d(1, 2, 3))).norm(), 0.0, 1e-12);
}

TEST(CubeTest, DegenerateBoxes) {
  EXPECT_EQ(Cube::Around(Box3f{}, 0.1).side, 1.0);
  Box3f point;
  point.Extend(Vec3f(5, 6, 7));
  const Cube unit = Cube::Around(point, 0.1);
  EXPECT_EQ(unit.side, 1.0);
  EXPECT_EQ(unit.CellOf(Vec3f(5, 6, 7), 1), (Cell{1, 1, 1}));
  Box3f far;
  far.Extend(Vec3f(3e20f, 0, 0));
  const Cube big = Cube::Around(far, 0.1);
  EXPECT_GT(big.side, 1e14);  // side 1 would put the point on the cube's lower face
  const Cell mid = big.CellOf(Vec3f(3e20f, 0, 0), kMaxOctreeDepth);
  for (uint32_t v : {mid.x, mid.y, mid.z}) {
    EXPECT_TRUE(v == (1u << 20) || v == (1u << 20) - 1) << v;
  }
}

TEST(CubeTest, CellOfIsConsistentAcrossLevelsAndClamps) {
  constexpr uint64_t kSeed = 21;
  SCOPED_TRACE(::testing::Message() << "seed " << kSeed);
  const PointBatch points = testing::UniformCube(5000, kSeed, -3.0f, 3.0f);
  const Cube cube{Vec3d(-2, -2, -2), 4.0};
  for (const Vec3f& p : points.positions()) {
    const Cell deep = cube.CellOf(p, kMaxOctreeDepth);
    for (int level = 0; level <= kMaxOctreeDepth; ++level) {
      const int shift = kMaxOctreeDepth - level;
      ASSERT_EQ(cube.CellOf(p, level), (Cell{deep.x >> shift, deep.y >> shift, deep.z >> shift}));
    }
  }
  EXPECT_EQ(cube.CellOf(Vec3f(-5, 0, 5), 3), (Cell{0, 4, 7}));
  EXPECT_EQ(cube.CellOf(Vec3f(1.999f, -2, 2), 1), (Cell{1, 0, 1}));
}

TEST(OctreeTest, EveryPointInExactlyOneLeaf) {
  for (uint64_t seed : {1, 2, 3}) {
    for (int capacity : {1, 5, 20, 100}) {
      SCOPED_TRACE(::testing::Message() << "seed " << seed << " capacity " << capacity);
      for (bool sphere : {false, true}) {
        PointBatch points =
            sphere ? testing::UniformSphere(20000, seed) : testing::UniformCube(20000, seed);
        const OctreeOptions options{.leaf_capacity = capacity};
        const Octree tree = Octree::Build(points, options);
        ExpectValidTree(tree, points, options);
      }
    }
  }
}

// Large nodes (over 2^16 points) are split in place, small subtrees from Morton codes: the
// larger clouds below exercise both.
TEST(OctreeTest, EveryPointInExactlyOneLeafLargeClouds) {
  constexpr uint64_t kSeed = 14;
  SCOPED_TRACE(::testing::Message() << "seed " << kSeed);
  for (int capacity : {1, 20}) {
    for (bool sphere : {false, true}) {
      PointBatch points =
          sphere ? testing::UniformSphere(300000, kSeed) : testing::UniformCube(300000, kSeed);
      const OctreeOptions options{.leaf_capacity = capacity};
      const Octree tree = Octree::Build(points, options);
      ExpectValidTree(tree, points, options);
    }
  }
  PointBatch points = testing::UniformCube(300000, kSeed);
  const OctreeOptions shallow{.leaf_capacity = 1, .max_depth = 5};
  const Octree tree = Octree::Build(points, shallow);
  ExpectValidTree(tree, points, shallow);
}

void ExpectAttributesTravelWithPoints(size_t n, uint64_t seed, const OctreeOptions& options) {
  SCOPED_TRACE(::testing::Message() << n << " points, seed " << seed);
  const PointBatch plain = testing::UniformSphere(n, seed);
  PointBatch points(Attributes{.normals = true, .features = true});
  for (size_t i = 0; i < plain.size(); ++i) {
    const auto f = static_cast<float>(i);  // exact below 2^24
    points.Append(plain.positions()[i], Vec3f(f, -f, 0.5f * f), static_cast<Feature>(i % 3));
  }
  const Octree tree = Octree::Build(points, options);
  ExpectValidTree(tree, points, options);
  std::vector<bool> seen(points.size(), false);
  for (size_t k = 0; k < points.size(); ++k) {
    const Vec3f n = points.normals()[k];
    const auto i = static_cast<size_t>(n.x());
    ASSERT_LT(i, points.size());
    ASSERT_FALSE(seen[i]) << "original point " << i << " appears twice";
    seen[i] = true;
    ASSERT_EQ(n, Vec3f(n.x(), -n.x(), 0.5f * n.x()));
    ASSERT_EQ(points.positions()[k], plain.positions()[i]);
    ASSERT_EQ(points.features()[k], static_cast<Feature>(i % 3));
  }
}

TEST(OctreeTest, ReorderingKeepsAttributesWithTheirPoint) {
  ExpectAttributesTravelWithPoints(50000, 4, OctreeOptions{});
  ExpectAttributesTravelWithPoints(250000, 4, OctreeOptions{});
  // Leaves of more than 2^16 points at max_depth: the in-place split alone.
  ExpectAttributesTravelWithPoints(250000, 4, OctreeOptions{.max_depth = 1});
}

TEST(OctreeTest, IdenticalPointsTerminateAtMaxDepth) {
  PointBatch points;
  for (int i = 0; i < 10000; ++i) points.Append(Vec3f(0.25f, -7.0f, 1e3f));
  const OctreeOptions options;
  const Octree tree = Octree::Build(points, options);
  ASSERT_EQ(tree.leaves().size(), 1u);
  EXPECT_EQ(tree.leaves()[0].key.level(), kMaxOctreeDepth);
  EXPECT_EQ(tree.leaves()[0].count, 10000u);
  ExpectValidTree(tree, points, options);

  const OctreeOptions shallow{.max_depth = 5};
  const Octree tree5 = Octree::Build(points, shallow);
  ASSERT_EQ(tree5.leaves().size(), 1u);
  EXPECT_EQ(tree5.leaves()[0].key.level(), 5);

  // More than 2^16: the in-place split all the way down.
  PointBatch many;
  for (int i = 0; i < 100000; ++i) many.Append(Vec3f(-3.0f, 2.0f, 1.0f));
  const Octree deep = Octree::Build(many, options);
  ASSERT_EQ(deep.leaves().size(), 1u);
  EXPECT_EQ(deep.leaves()[0].key.level(), kMaxOctreeDepth);
  EXPECT_EQ(deep.leaves()[0].count, 100000u);
}

TEST(OctreeTest, IdenticalPointsAmongOthers) {
  constexpr uint64_t kSeed = 5;
  SCOPED_TRACE(::testing::Message() << "seed " << kSeed);
  PointBatch points = testing::UniformCube(3000, kSeed);
  for (int i = 0; i < 500; ++i) points.Append(Vec3f(0.1f, 0.2f, 0.3f));
  const OctreeOptions options{.leaf_capacity = 8};
  const Octree tree = Octree::Build(points, options);
  ExpectValidTree(tree, points, options);
  const int64_t at = tree.FindLeafContaining(
      NodeKey::FromCell(kMaxOctreeDepth, tree.root().CellOf(Vec3f(0.1f, 0.2f, 0.3f), 21)));
  ASSERT_GE(at, 0);
  EXPECT_EQ(tree.leaves()[at].key.level(), kMaxOctreeDepth);
  EXPECT_GE(tree.leaves()[at].count, 500u);
}

TEST(OctreeTest, SinglePointAndEmptyCloud) {
  PointBatch one;
  one.Append(Vec3f(1, 2, 3));
  const Octree tree = Octree::Build(one, OctreeOptions{});
  ASSERT_EQ(tree.leaves().size(), 1u);
  EXPECT_EQ(tree.leaves()[0].key, NodeKey());
  EXPECT_EQ(tree.leaves()[0].count, 1u);
  EXPECT_EQ(tree.FindLeafContaining(NodeKey().Child(3)), 0);
  std::vector<uint32_t> neighbours{7};
  tree.Neighbours(0, neighbours);
  EXPECT_TRUE(neighbours.empty());

  const OctreeOptions split_all{.leaf_capacity = 0};
  const Octree deep = Octree::Build(one, split_all);
  ASSERT_EQ(deep.leaves().size(), 1u);
  EXPECT_EQ(deep.leaves()[0].key.level(), kMaxOctreeDepth);

  PointBatch none;
  const Octree empty = Octree::Build(none, OctreeOptions{});
  EXPECT_TRUE(empty.leaves().empty());
  EXPECT_EQ(empty.FindLeafContaining(NodeKey()), -1);
  EXPECT_EQ(empty.FindLeafContaining(NodeKey().Child(5)), -1);
}

TEST(OctreeTest, MaxDepthLimitsTheTree) {
  constexpr uint64_t kSeed = 6;
  SCOPED_TRACE(::testing::Message() << "seed " << kSeed);
  for (int max_depth : {0, 1, 3}) {
    PointBatch points = testing::UniformSphere(100000, kSeed);
    const OctreeOptions options{.max_depth = max_depth};
    const Octree tree = Octree::Build(points, options);
    ExpectValidTree(tree, points, options);
    for (const Leaf& leaf : tree.leaves()) EXPECT_EQ(leaf.key.level(), max_depth);
  }
}

TEST(OctreeTest, GivenRootCubeClampsOutsidePoints) {
  constexpr uint64_t kSeed = 7;
  SCOPED_TRACE(::testing::Message() << "seed " << kSeed);
  PointBatch points = testing::UniformCube(10000, kSeed, -1.0f, 1.0f);
  const Cube shifted{Vec3d(-0.8, -1.2, -1.0), 2.0};  // some points stick out
  const OctreeOptions options{.leaf_capacity = 10};
  const Octree tree = Octree::Build(points, shifted, options);
  EXPECT_EQ(tree.root().min, shifted.min);
  ExpectValidTree(tree, points, options);
}

TEST(OctreeTest, LargeCoordinates) {
  constexpr uint64_t kSeed = 8;
  SCOPED_TRACE(::testing::Message() << "seed " << kSeed);
  PointBatch points = testing::UniformSphere(20000, kSeed, 100.0f, Vec3f(1e6f, -2e6f, 5e5f));
  const OctreeOptions options;
  const Octree tree = Octree::Build(points, options);
  ExpectValidTree(tree, points, options);
}

TEST(OctreeTest, FindLeafContainingMatchesLinearScan) {
  constexpr uint64_t kSeed = 9;
  SCOPED_TRACE(::testing::Message() << "seed " << kSeed);
  PointBatch points = testing::UniformSphere(5000, kSeed);
  const Octree tree = Octree::Build(points, OctreeOptions{.leaf_capacity = 6});
  const std::span<const Leaf> leaves = tree.leaves();
  auto linear = [&](NodeKey key) -> int64_t {
    for (size_t i = 0; i < leaves.size(); ++i) {
      if (leaves[i].key.Contains(key)) return static_cast<int64_t>(i);
    }
    return -1;
  };
  for (size_t i = 0; i < leaves.size(); ++i) {
    ASSERT_EQ(tree.FindLeafContaining(leaves[i].key), static_cast<int64_t>(i));
    if (leaves[i].key.level() > 0) {
      ASSERT_EQ(tree.FindLeafContaining(leaves[i].key.Parent()), -1);
    }
  }
  std::mt19937_64 rng(kSeed);
  int found = 0;
  for (int t = 0; t < 20000; ++t) {
    const int level = static_cast<int>(rng() % 12);
    const uint64_t mask = (uint64_t{1} << level) - 1;
    const Cell c{static_cast<uint32_t>(rng() & mask), static_cast<uint32_t>(rng() & mask),
                 static_cast<uint32_t>(rng() & mask)};
    const NodeKey key = NodeKey::FromCell(level, c);
    const int64_t expected = linear(key);
    found += expected >= 0;
    ASSERT_EQ(tree.FindLeafContaining(key), expected) << "key " << key.value();
  }
  EXPECT_GT(found, 100);
}

TEST(OctreeTest, DeterministicAcrossThreadCounts) {
  constexpr uint64_t kSeed = 10;
  SCOPED_TRACE(::testing::Message() << "seed " << kSeed);
  // Large enough for the parallel partition of the upper levels.
  const PointBatch original = testing::UniformSphere(400000, kSeed);
  auto build = [&](int threads, PointBatch& points) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    points = original.Clone();
    return Octree::Build(points, OctreeOptions{});
  };
  PointBatch points1, points2;
  const Octree tree1 = build(1, points1);
  const Octree tree2 = build(2, points2);
  ASSERT_EQ(tree1.leaves().size(), tree2.leaves().size());
  for (size_t i = 0; i < tree1.leaves().size(); ++i) {
    const Leaf& a = tree1.leaves()[i];
    const Leaf& b = tree2.leaves()[i];
    ASSERT_TRUE(a.key == b.key && a.begin == b.begin && a.count == b.count) << "leaf " << i;
  }
  ASSERT_TRUE(std::equal(points1.positions().begin(), points1.positions().end(),
                         points2.positions().begin()));
  ExpectValidTree(tree1, points1, OctreeOptions{});
}

}  // namespace
}  // namespace pcm

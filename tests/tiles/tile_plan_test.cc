// Tiles from cell counts: a partition of the cloud into nodes of the global octree.
#include "core/tiles/tile_plan.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <utility>
#include <vector>

#include "core/geometry/box.h"
#include "tests/support/models.h"

namespace pcm {
namespace {

CellCounts CountInChunks(const PointBatch& cloud, const Cube& root, int level, size_t chunk) {
  CellCounts counts(root, level);
  for (size_t begin = 0; begin < cloud.size(); begin += chunk) {
    CellCounts part(root, level);
    const size_t n = std::min(chunk, cloud.size() - begin);
    part.Add(cloud.positions().subspan(begin, n));
    counts.Merge(part);
  }
  return counts;
}

// Levels counted in a flat table (up to kDenseCountLevel) and sparsely (deeper) give the cells
// Cube::CellOf gives, however the points are split.
TEST(TilePlanTest, CountsAreTheCellsOfThePointsAtEveryLevel) {
  const auto model = testing::SampleModel("fandisk.off", 50'000, 3);
  const PointBatch& cloud = model.samples.points;
  const Cube root = Cube::Around(BoundingBox(cloud.positions()), 1e-3);
  for (const int level : {1, 4, kDenseCountLevel, kDenseCountLevel + 1, 9}) {
    std::map<uint64_t, uint64_t> expected;
    for (const Vec3f& p : cloud.positions()) {
      ++expected[NodeKey::FromCell(level, root.CellOf(p, level)).path()];
    }
    const CellCounts whole = CountInChunks(cloud, root, level, cloud.size());
    const CellCounts chunked = CountInChunks(cloud, root, level, 777);
    EXPECT_EQ(whole.total(), cloud.size());
    EXPECT_EQ(chunked.total(), cloud.size());
    for (const CellCounts* counts : {&whole, &chunked}) {
      ASSERT_EQ(counts->cells().size(), expected.size()) << "level " << level;
      size_t i = 0;
      for (const auto& [path, n] : expected) {
        ASSERT_EQ(counts->cells()[i++], std::make_pair(path, n)) << "level " << level;
      }
    }
  }
}

// TileLookup names the tile TilePlan::TileOf names, from its table (count level up to
// kDenseCountLevel) or the plan's search (deeper), and -1 where no tile is.
TEST(TilePlanTest, LookupNamesTheTileOfThePlan) {
  const auto model = testing::SampleModel("fandisk.off", 50'000, 3);
  const PointBatch& cloud = model.samples.points;
  const Cube root = Cube::Around(BoundingBox(cloud.positions()), 1e-3);
  for (const int level : {3, kDenseCountLevel, kDenseCountLevel + 2}) {
    const TilePlan plan = PlanTiles(CountInChunks(cloud, root, level, 4096), 500);
    ASSERT_GT(plan.tiles.size(), 20u) << "level " << level;
    const TileLookup lookup(plan, root);
    std::vector<uint64_t> per_tile(plan.tiles.size(), 0);
    for (const Vec3f& p : cloud.positions()) {
      const int64_t t = lookup.TileOf(p);
      ASSERT_EQ(t, plan.TileOf(root, p)) << "level " << level;
      ASSERT_GE(t, 0);
      ++per_tile[static_cast<size_t>(t)];
    }
    for (size_t t = 0; t < plan.tiles.size(); ++t) EXPECT_EQ(per_tile[t], plan.tiles[t].points);
    // The centres of the count level's cells that no tile covers.
    size_t uncovered = 0;
    const double side = root.CellSide(level);
    for (uint64_t path = 0; path < (uint64_t{1} << (3 * level)); path += 7) {
      if (plan.TileOfPath(path) >= 0) continue;
      const NodeKey cell = NodeKey::FromValue((uint64_t{1} << (3 * level)) | path);
      const Vec3f centre = (root.NodeMin(cell) + Vec3d::Constant(side / 2)).cast<float>();
      ASSERT_EQ(plan.TileOf(root, centre), -1) << "level " << level;
      ASSERT_EQ(lookup.TileOf(centre), -1) << "level " << level;
      ++uncovered;
    }
    EXPECT_GT(uncovered, 0u) << "level " << level;
  }
}

// Fandisk at 200 k points, tiles of at most 2,000: hundreds of tiles, each a node of the global
// octree, together holding every point once.
TEST(TilePlanTest, TilesPartitionTheCloudIntoNodesOfTheGlobalOctree) {
  auto model = testing::SampleModel("fandisk.off", 200'000, 5);
  PointBatch cloud = model.samples.points.Clone();
  const uint64_t budget = 2'000;
  const Cube root = Cube::Around(BoundingBox(cloud.positions()), 1e-3);
  const int level = CountLevelFor(cloud.size(), budget);
  const TilePlan plan = PlanTiles(CountInChunks(cloud, root, level, 4096), budget);
  std::printf("count level %d: %zu tiles, %lu oversized\n", level, plan.tiles.size(),
              static_cast<unsigned long>(plan.oversized));
  EXPECT_GT(plan.tiles.size(), 100u);
  EXPECT_EQ(plan.oversized, 0u);

  uint64_t sum = 0;
  for (size_t t = 0; t < plan.tiles.size(); ++t) {
    EXPECT_LE(plan.tiles[t].points, budget);
    EXPECT_GT(plan.tiles[t].points, 0u);
    sum += plan.tiles[t].points;
    if (t > 0) {
      EXPECT_LE(plan.tiles[t - 1].key.MortonEnd(), plan.tiles[t].key.MortonBegin());
    }
  }
  EXPECT_EQ(sum, cloud.size());

  // Every point lies in the tile TileOf names, and the tiles' counts are what TileOf gives.
  std::vector<uint64_t> per_tile(plan.tiles.size(), 0);
  for (const Vec3f& p : cloud.positions()) {
    const int64_t t = plan.TileOf(root, p);
    ASSERT_GE(t, 0);
    const NodeKey cell = NodeKey::FromCell(kMaxOctreeDepth, root.CellOf(p, kMaxOctreeDepth));
    ASSERT_TRUE(plan.tiles[t].key.Contains(cell));
    ++per_tile[t];
  }
  for (size_t t = 0; t < plan.tiles.size(); ++t) EXPECT_EQ(per_tile[t], plan.tiles[t].points);

  // The global octree (leaf capacity far below the budget) never has a leaf holding a whole
  // tile and more: each leaf lies inside one tile.
  const Octree tree = Octree::Build(cloud, root, OctreeOptions{});
  for (const Leaf& leaf : tree.leaves()) {
    const int64_t t = plan.TileOf(root, cloud.positions()[leaf.begin]);
    ASSERT_GE(t, 0);
    EXPECT_TRUE(plan.tiles[t].key.Contains(leaf.key))
        << "leaf level " << leaf.key.level() << " tile level " << plan.tiles[t].key.level();
  }
}

// What makes tiles exact: each tile's own subtree, built from the tile's points alone (in input
// order), has the whole cloud's leaves there, point for point.
TEST(TilePlanTest, EachTilesSubtreeIsTheGlobalTreeThere) {
  const auto model = testing::SampleModel("fandisk.off", 200'000, 5);
  const PointBatch& input = model.samples.points;
  const Cube root = Cube::Around(BoundingBox(input.positions()), 1e-3);
  const TilePlan plan = PlanTiles(CountInChunks(input, root, 6, 4096), 3'000);
  ASSERT_GT(plan.tiles.size(), 50u);
  PointBatch whole = input.Clone();
  const Octree global = Octree::Build(whole, root, OctreeOptions{});

  std::vector<PointBatch> tiles;
  for (size_t t = 0; t < plan.tiles.size(); ++t) tiles.emplace_back(input.attributes());
  for (size_t i = 0; i < input.size(); ++i) {
    tiles[plan.TileOf(root, input.positions()[i])].AppendFrom(input, i);
  }
  size_t next_leaf = 0;
  for (size_t t = 0; t < plan.tiles.size(); ++t) {
    const Octree tile = Octree::BuildSubtree(tiles[t], root, plan.tiles[t].key, OctreeOptions{});
    for (const Leaf& leaf : tile.leaves()) {
      ASSERT_LT(next_leaf, global.leaves().size());
      const Leaf& expected = global.leaves()[next_leaf++];
      ASSERT_EQ(leaf.key, expected.key) << "tile " << t;
      ASSERT_EQ(leaf.count, expected.count) << "tile " << t;
      for (uint32_t k = 0; k < leaf.count; ++k) {
        ASSERT_EQ(tiles[t].positions()[leaf.begin + k], whole.positions()[expected.begin + k]);
        ASSERT_EQ(tiles[t].normals()[leaf.begin + k], whole.normals()[expected.begin + k]);
      }
    }
  }
  EXPECT_EQ(next_leaf, global.leaves().size());
}

TEST(TilePlanTest, SmallCloudIsOneTileAndDenseCellsAreOversized) {
  auto model = testing::SampleModel("bunny.off", 5'000, 1);
  const PointBatch& cloud = model.samples.points;
  const Cube root = Cube::Around(BoundingBox(cloud.positions()), 1e-3);
  const TilePlan one = PlanTiles(CountInChunks(cloud, root, 4, 1000), 1'000'000);
  ASSERT_EQ(one.tiles.size(), 1u);
  EXPECT_EQ(one.tiles[0].key, NodeKey());
  EXPECT_EQ(one.tiles[0].points, cloud.size());

  // A budget below what a count-level-1 cell holds: those cells are tiles all the same.
  const TilePlan coarse = PlanTiles(CountInChunks(cloud, root, 1, 1000), 10);
  EXPECT_LE(coarse.tiles.size(), 8u);
  EXPECT_EQ(coarse.oversized, coarse.tiles.size());
}

TEST(TilePlanTest, CountLevelGrowsWithPointsPerTile) {
  EXPECT_EQ(CountLevelFor(1000, 1'000'000), 1);
  EXPECT_LT(CountLevelFor(1'000'000, 100'000), CountLevelFor(100'000'000, 100'000));
  EXPECT_EQ(CountLevelFor(uint64_t{1} << 40, 1), 10);
}

}  // namespace
}  // namespace pcm

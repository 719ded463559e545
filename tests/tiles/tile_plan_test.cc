// Tiles from cell counts: a partition of the cloud into nodes of the global octree.
#include "core/tiles/tile_plan.h"

#include <gtest/gtest.h>

#include <cstdio>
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

TEST(TilePlanTest, CountsDoNotDependOnChunking) {
  const auto model = testing::SampleModel("fandisk.off", 50'000, 3);
  const PointBatch& cloud = model.samples.points;
  const Cube root = Cube::Around(BoundingBox(cloud.positions()), 1e-3);
  const CellCounts whole = CountInChunks(cloud, root, 6, cloud.size());
  const CellCounts chunked = CountInChunks(cloud, root, 6, 777);
  EXPECT_EQ(whole.total(), cloud.size());
  EXPECT_EQ(chunked.total(), cloud.size());
  ASSERT_EQ(whole.cells().size(), chunked.cells().size());
  for (size_t i = 0; i < whole.cells().size(); ++i) {
    EXPECT_EQ(whole.cells()[i], chunked.cells()[i]) << "cell " << i;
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

// SimplifyTiled against Simplify: a cloud cut into hundreds of tiles, as the tiled engine cuts it,
// simplifies to the whole cloud's points, byte for byte.
#include <cstdio>
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include "core/geometry/box.h"
#include "core/simplify/orientation.h"
#include "core/simplify/simplify.h"
#include "core/tiles/tile_plan.h"
#include "tests/support/models.h"

namespace pcm {
namespace {

// A cloud's tiles held in memory, planned as the engine plans them (core/tiles/tile_plan.h).
class MemoryTiles final : public SimplifyTiles {
 public:
  MemoryTiles(const PointBatch& cloud, uint64_t budget)
      : root_(Cube::Around(BoundingBox(cloud.positions()), OctreeOptions{}.margin)) {
    CellCounts counts(root_, CountLevelFor(cloud.size(), budget));
    counts.Add(cloud.positions());
    plan_ = PlanTiles(counts, budget);
    batches_.resize(plan_.tiles.size());
    for (const Vec3f& p : cloud.positions()) {
      batches_[static_cast<size_t>(plan_.TileOf(root_, p))].Append(p);
    }
  }
  const Cube& root() const override { return root_; }
  size_t tiles() const override { return plan_.tiles.size(); }
  NodeKey key(size_t tile) const override { return plan_.tiles[tile].key; }
  uint64_t points(size_t tile) const override { return plan_.tiles[tile].points; }
  Result<PointBatch> Read(size_t tile) override {
    PointBatch copy;
    copy.AppendAll(batches_[tile]);
    return copy;
  }

 private:
  Cube root_;
  TilePlan plan_;
  std::vector<PointBatch> batches_;
};

const PointBatch& Sampled(const std::string& name) {
  static std::map<std::string, PointBatch> clouds;
  auto it = clouds.find(name);
  if (it == clouds.end()) {
    PointBatch positions;
    positions.AppendAll(testing::SampleModel(name, 1'000'000, 7).samples.points);
    it = clouds.emplace(name, std::move(positions)).first;
  }
  return it->second;
}

struct Case {
  const char* model;
  double rate;
};

class TiledSimplifyTest : public ::testing::TestWithParam<Case> {};

TEST_P(TiledSimplifyTest, HundredsOfTilesGiveTheWholeCloudsPointsByteForByte) {
  const Case c = GetParam();
  const PointBatch& cloud = Sampled(c.model);
  SimplifyOptions options;
  options.rate = c.rate;
  PointBatch copy;
  copy.AppendAll(cloud);
  const auto whole = Simplify(std::move(copy), options);
  ASSERT_TRUE(whole.ok()) << whole.status().ToString();

  MemoryTiles tiles(cloud, kOrientationBlockPoints);
  std::printf("%s at rate %.2f: %zu tiles of at most %llu points\n", c.model, c.rate, tiles.tiles(),
              static_cast<unsigned long long>(kOrientationBlockPoints));
  ASSERT_GE(tiles.tiles(), 100u);
  for (int threads : {1, 2}) {
    tbb::task_arena arena(threads);
    PointBatch joined(Attributes{.normals = true, .features = true});
    size_t next_tile = 0;
    const auto stats = arena.execute([&] {
      return SimplifyTiled(tiles, options, [&](size_t tile, PointBatch&& part) {
        EXPECT_EQ(tile, next_tile++);
        joined.AppendAll(part);
        return Status::Ok();
      });
    });
    ASSERT_TRUE(stats.ok()) << stats.status().ToString();
    EXPECT_EQ(next_tile, tiles.tiles());
    EXPECT_EQ(stats->output_points, whole->stats.output_points);
    EXPECT_EQ(stats->leaves, whole->stats.leaves);
    EXPECT_EQ(stats->leaves_by_class, whole->stats.leaves_by_class);
    EXPECT_EQ(stats->special_merged, whole->stats.special_merged);
    const PointBatch& expected = whole->points;
    ASSERT_EQ(joined.size(), expected.size()) << threads << " threads";
    size_t differ = 0;
    for (size_t i = 0; i < joined.size(); ++i) {
      differ += !(joined.positions()[i] == expected.positions()[i] &&
                  joined.normals()[i] == expected.normals()[i] &&
                  joined.features()[i] == expected.features()[i]);
    }
    EXPECT_EQ(differ, 0u) << threads << " threads";
  }
}

INSTANTIATE_TEST_SUITE_P(BundledModels, TiledSimplifyTest,
                         ::testing::Values(Case{"bunny.off", 0.1}, Case{"fandisk.off", 0.1},
                                           Case{"fandisk.off", 0.6}));

TEST(TiledSimplifyRulesTest, TilesWhoseParentsHoldTooFewPointsAreRefused) {
  const PointBatch& cloud = Sampled("fandisk.off");
  MemoryTiles tiles(cloud, 500);
  const auto stats = SimplifyTiled(tiles, {}, [](size_t, PointBatch&&) { return Status::Ok(); });
  ASSERT_FALSE(stats.ok());
  EXPECT_EQ(stats.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(stats.status().message().find("budget of at least 4096"), std::string::npos)
      << stats.status().message();
}

}  // namespace
}  // namespace pcm

// RefineRoundTiled on its own, its tiles held in memory: one round over tens of tiles gives the
// points of Refine's one round, byte for byte, with and without the cut across tiles, at one and
// two threads.
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "core/geometry/box.h"
#include "core/refine/refine.h"
#include "core/refine/tiled_refine.h"
#include "core/tiles/tile_plan.h"

namespace pcm {
namespace {

// `n` points on an ellipsoid with a crease along its equator's x > 0 half, outward normals.
PointBatch Ellipsoid(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> g(0, 1);
  PointBatch cloud(Attributes{.normals = true, .features = true});
  while (cloud.size() < n) {
    const Vec3f v(g(rng), g(rng), g(rng));
    if (v.norm() < 1e-3f) continue;
    const Vec3f u = v.normalized();
    const Vec3f p(2 * u.x(), u.y(), 0.5f * u.z());
    const Vec3f normal = Vec3f(u.x() / 2, u.y(), 2 * u.z()).normalized();
    const bool crease = std::abs(u.z()) < 0.01f && u.x() > 0;
    cloud.Append(p, normal, crease ? Feature::kCrease : Feature::kFlat);
  }
  return cloud;
}

// A cloud cut into the tiles of a plan over `root`, held in memory.
class MemoryTiles final : public CloudTiles {
 public:
  MemoryTiles(const PointBatch& cloud, const Cube& root, uint64_t budget) : root_(root) {
    CellCounts counts(root, CountLevelFor(cloud.size(), budget));
    counts.Add(cloud.positions());
    plan_ = PlanTiles(counts, budget);
    for (size_t t = 0; t < plan_.tiles.size(); ++t) tiles_.emplace_back(cloud.attributes());
    for (size_t i = 0; i < cloud.size(); ++i) {
      tiles_[static_cast<size_t>(plan_.TileOf(root, cloud.positions()[i]))].AppendFrom(cloud, i);
    }
    for (const PointBatch& tile : tiles_) counts_.push_back(tile.size());
  }
  const Cube& root() const override { return root_; }
  size_t tiles() const override { return tiles_.size(); }
  NodeKey key(size_t tile) const override { return plan_.tiles[tile].key; }
  uint64_t points(size_t tile) const override { return counts_[tile]; }
  Result<PointBatch> Read(size_t tile) override { return std::move(tiles_[tile]); }

 private:
  Cube root_;
  TilePlan plan_;
  std::vector<PointBatch> tiles_;
  std::vector<uint64_t> counts_;  // the tiles' sizes, once they have been read
};

bool SameBytes(const PointBatch& a, const PointBatch& b) {
  auto same = [](auto x, auto y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size_bytes()) == 0;
  };
  return same(a.positions(), b.positions()) && same(a.normals(), b.normals()) &&
         same(a.features(), b.features());
}

TEST(TiledRefineTest, ARoundOverTilesGivesTheWholeRoundsPoints) {
  const PointBatch cloud = Ellipsoid(20000, 5);
  // A first round's cube: around the box, not shifted.
  const Cube root = Cube::Around(BoundingBox(cloud.positions()), 1e-3);
  // 9 new points a point: more than any round can make (no cut); 1 a point: the cut.
  for (const uint64_t needed : {9 * cloud.size(), cloud.size()}) {
    RefineOptions options;
    options.target_points = cloud.size() + needed;
    options.max_rounds = 1;
    auto whole = Refine(cloud.Clone(), options);
    ASSERT_TRUE(whole.ok()) << whole.status().ToString();
    for (const int threads : {1, 2}) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
      MemoryTiles tiles(cloud, root, 1000);
      ASSERT_GE(tiles.tiles(), 20u);
      PointBatch points(cloud.attributes()), added(cloud.attributes());
      auto round = RefineRoundTiled(
          tiles, needed, options,
          [&](size_t, const PointBatch& tile, size_t own) {
            for (size_t i = 0; i < tile.size(); ++i) (i < own ? points : added).AppendFrom(tile, i);
            return Status::Ok();
          },
          {}, TiledRoundOptions{.max_in_flight = 2, .scratch = nullptr});
      ASSERT_TRUE(round.ok()) << round.status().ToString();
      points.AppendAll(added);
      ASSERT_EQ(whole->stats.rounds.size(), 1u);
      EXPECT_EQ(round->round.candidates, whole->stats.rounds[0].candidates) << needed;
      EXPECT_EQ(round->round.added, whole->stats.rounds[0].added) << needed;
      EXPECT_EQ(round->added_by_feature, whole->stats.added_by_feature) << needed;
      EXPECT_TRUE(SameBytes(points, whole->points))
          << needed << " needed, " << threads << " threads, " << tiles.tiles() << " tiles";
      if (needed == cloud.size()) {
        EXPECT_EQ(round->round.added, needed) << "the cut";
      }
    }
  }
}

TEST(TiledRefineTest, BadRoundsAreRefused) {
  PointBatch no_normals;
  no_normals.Append(Vec3f(0, 0, 0));
  no_normals.Append(Vec3f(1, 0, 0));
  const Cube root = Cube::Around(BoundingBox(no_normals.positions()), 1e-3);
  MemoryTiles tiles(no_normals, root, 1000);
  RefineOptions options;
  options.factor = 2;
  auto ignore = [](size_t, const PointBatch&, size_t) { return Status::Ok(); };
  auto round = RefineRoundTiled(tiles, 2, options, ignore);
  ASSERT_FALSE(round.ok());
  EXPECT_EQ(round.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(round.status().message().find("normals"), std::string::npos);
  EXPECT_EQ(RefineRoundTiled(tiles, 0, options, ignore).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace pcm

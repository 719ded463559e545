// SimplifyTiled against Simplify: a cloud cut into hundreds of tiles, as the tiled engine cuts it,
// simplifies to the whole cloud's points, byte for byte.
#include <algorithm>
#include <cstdio>
#include <map>
#include <mutex>
#include <span>
#include <string>
#include <utility>
#include <vector>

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

// A TileScratch in memory that logs, in one sequence with the output, every read of a tile's
// points in leaf order (its "sorted" blob), whichever pass reads them.
class LoggingScratch final : public TileScratch {
 public:
  struct Event {
    bool emitted;  // else a read of the tile's points
    size_t tile;
  };

  using TileScratch::Write;
  Status Write(size_t tile, const char* name,
               std::span<const std::span<const uint8_t>> pieces) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::vector<uint8_t>& blob = blobs_[{tile, name}];
    blob.clear();
    for (const auto& piece : pieces) blob.insert(blob.end(), piece.begin(), piece.end());
    return Status::Ok();
  }
  Result<std::vector<uint8_t>> Read(size_t tile, const char* name, uint64_t offset,
                                    uint64_t bytes) const override {
    const std::lock_guard<std::mutex> lock(mutex_);
    LogRead(tile, name);
    const std::vector<uint8_t>& blob = blobs_.at({tile, name});
    const uint64_t begin = std::min<uint64_t>(offset, blob.size());
    const uint64_t end = begin + std::min<uint64_t>(bytes, blob.size() - begin);
    return std::vector<uint8_t>(blob.begin() + begin, blob.begin() + end);
  }
  Status ReadInto(size_t tile, const char* name, uint64_t offset,
                  std::span<uint8_t> into) const override {
    const std::lock_guard<std::mutex> lock(mutex_);
    LogRead(tile, name);
    const std::vector<uint8_t>& blob = blobs_.at({tile, name});
    if (offset + into.size() > blob.size()) return DataLossError("short blob");
    std::copy_n(blob.begin() + offset, into.size(), into.begin());
    return Status::Ok();
  }
  void Remove(size_t tile, const char* name) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    blobs_.erase({tile, name});
  }

  void LogEmitted(size_t tile) {
    const std::lock_guard<std::mutex> lock(mutex_);
    events_.push_back({true, tile});
  }
  std::vector<Event> events() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return events_;
  }

 private:
  void LogRead(size_t tile, const char* name) const {
    if (std::string(name) == "sorted") events_.push_back({false, tile});
  }

  mutable std::mutex mutex_;
  std::map<std::pair<size_t, std::string>, std::vector<uint8_t>> blobs_;
  mutable std::vector<Event> events_;
};

// The output streams: the first tile's points are emitted while most tiles are still to be read
// by the last pass (not once every tile is done), with the tiles waiting in a scratch between
// passes as the engine's do on disk, and the result is still the whole cloud's.
TEST(TiledSimplifyStreamingTest, TheFirstTilesPointsLeaveBeforeMostTilesAreReadForTheLastTime) {
  const PointBatch& cloud = Sampled("fandisk.off");
  MemoryTiles tiles(cloud, kOrientationBlockPoints);
  const size_t n = tiles.tiles();
  ASSERT_GE(n, 100u);
  LoggingScratch scratch;
  SimplifyOptions options;
  options.rate = 0.1;
  size_t output = 0;
  const auto stats = SimplifyTiled(
      tiles, options,
      [&](size_t tile, PointBatch&& part) {
        scratch.LogEmitted(tile);
        output += part.size();
        return Status::Ok();
      },
      JobContext{}, TiledRunOptions{.max_in_flight = 2, .scratch = &scratch});
  ASSERT_TRUE(stats.ok()) << stats.status().ToString();
  EXPECT_EQ(output, stats->output_points);

  const std::vector<LoggingScratch::Event> events = scratch.events();
  std::vector<size_t> last_read(n, 0);  // per tile, the event of its last read
  size_t first_emitted = events.size();
  for (size_t i = 0; i < events.size(); ++i) {
    if (events[i].emitted) {
      first_emitted = std::min(first_emitted, i);
    } else {
      last_read[events[i].tile] = i;
    }
  }
  ASSERT_LT(first_emitted, events.size());
  size_t read_after = 0;  // tiles read for the last time after the first output
  for (size_t t = 0; t < n; ++t) read_after += last_read[t] > first_emitted;
  std::printf("%zu tiles: %zu read for the last time after the first output\n", n, read_after);
  EXPECT_GT(read_after, n * 9 / 10);
}

}  // namespace
}  // namespace pcm

// The distribute pass: points to tile files and back, and what a full disk does.
#include "core/tiles/tile_files.h"

#include <gtest/gtest.h>
#include <sys/mount.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/geometry/box.h"
#include "core/tiles/tile_plan.h"
#include "tests/support/models.h"
#include "tests/support/test_support.h"
#include "tests/tiles/fault_storage.h"

namespace pcm {
namespace {

using testing::FaultyStorage;
using testing::ScratchDir;

struct Distributed {
  PointBatch cloud{Attributes{.normals = true}};
  TilePlan plan;
  Cube root;
};

Distributed PlanFandisk(size_t points, uint64_t budget) {
  Distributed d;
  d.cloud = testing::SampleModel("fandisk.off", points, 11).samples.points.Clone();
  d.root = Cube::Around(BoundingBox(d.cloud.positions()), 1e-3);
  CellCounts counts(d.root, CountLevelFor(points, budget));
  counts.Add(d.cloud.positions());
  d.plan = PlanTiles(counts, budget);
  return d;
}

// Each point's tile in the plan.
std::vector<int64_t> TilesOf(const Distributed& d) {
  std::vector<int64_t> tile_of(d.cloud.size());
  for (size_t i = 0; i < d.cloud.size(); ++i) {
    tile_of[i] = d.plan.TileOf(d.root, d.cloud.positions()[i]);
  }
  return tile_of;
}

// Adds the cloud in chunks, the first of `first` points, each next one `growth` times larger plus
// 3 (odd sizes, some larger than a block of the parallel encoding); stops at the first error.
Status AddInChunks(TileFiles& files, const Distributed& d, const std::vector<int64_t>& tile_of,
                   size_t first, size_t growth) {
  for (size_t begin = 0, size = first; begin < d.cloud.size();
       begin += size, size = size * growth + 3) {
    const size_t end = std::min(d.cloud.size(), begin + size);
    PointBatch chunk(d.cloud.attributes());
    for (size_t i = begin; i < end; ++i) chunk.AppendFrom(d.cloud, i);
    PCM_RETURN_IF_ERROR(files.Add(chunk, std::span(tile_of).subspan(begin, end - begin)));
  }
  return Status::Ok();
}

TEST(TileFilesTest, EveryPointComesBackInItsTileInOrder) {
  const Distributed d = PlanFandisk(100'000, 1'500);
  ASSERT_GT(d.plan.tiles.size(), 50u);
  const std::vector<int64_t> tile_of = TilesOf(d);
  std::vector<std::vector<size_t>> expected(d.plan.tiles.size());
  for (size_t i = 0; i < d.cloud.size(); ++i) {
    ASSERT_GE(tile_of[i], 0);
    expected[tile_of[i]].push_back(i);
  }
  ScratchDir dir;
  auto storage = LocalTileStorage();
  for (const size_t growth : {1, 2, 7}) {  // chunks of 1 + 3k points, then growing ones
    SCOPED_TRACE("chunks growing " + std::to_string(growth) + " times");
    TileFiles files(*storage, dir.path(), d.plan.tiles.size(), d.cloud.attributes(), 4096);
    ASSERT_TRUE(AddInChunks(files, d, tile_of, 1, growth).ok());
    // Before Flush, a tile with a partly filled buffer cannot be read.
    size_t unreadable = 0;
    for (size_t t = 0; t < files.tiles(); ++t) {
      unreadable += files.Read(t).status().code() == StatusCode::kFailedPrecondition;
    }
    EXPECT_GT(unreadable, 0u);
    ASSERT_TRUE(files.Flush().ok());
    EXPECT_EQ(files.bytes_on_disk(), d.cloud.size() * 24);
    for (size_t t = 0; t < d.plan.tiles.size(); ++t) {
      EXPECT_EQ(files.points(t), d.plan.tiles[t].points);
      Result<PointBatch> tile = files.Read(t);
      ASSERT_TRUE(tile.ok()) << tile.status().ToString();
      ASSERT_EQ(tile->size(), expected[t].size());
      for (size_t k = 0; k < tile->size(); ++k) {
        ASSERT_EQ(tile->positions()[k], d.cloud.positions()[expected[t][k]]);
        ASSERT_EQ(tile->normals()[k], d.cloud.normals()[expected[t][k]]);
      }
    }
    files.Release(0);
    EXPECT_EQ(files.bytes_on_disk(), (d.cloud.size() - d.plan.tiles[0].points) * 24);
    EXPECT_EQ(files.peak_bytes_on_disk(), d.cloud.size() * 24);
  }
  EXPECT_EQ(dir.EntryCount(), 0u) << "tile files left behind";
}

TEST(TileFilesTest, FullDiskIsResourceExhaustedAndLeavesNothing) {
  const Distributed d = PlanFandisk(50'000, 1'000);
  ScratchDir dir;
  FaultyStorage storage(200'000);  // a sixth of the cloud's 1.2 MB
  Status failed;
  {
    TileFiles files(storage, dir.path(), d.plan.tiles.size(), d.cloud.attributes(), 2048);
    failed = AddInChunks(files, d, TilesOf(d), 1000, 1);
    if (failed.ok()) failed = files.Flush();
    ASSERT_EQ(failed.code(), StatusCode::kResourceExhausted) << failed.ToString();
    EXPECT_NE(failed.message().find("tile-"), std::string::npos) << failed.message();
    PointBatch one(d.cloud.attributes());
    one.AppendFrom(d.cloud, 0);
    EXPECT_EQ(files.Add(one, std::vector<int64_t>{0}).code(), StatusCode::kResourceExhausted)
        << "sticky";
    EXPECT_EQ(files.Read(0).status().code(), StatusCode::kResourceExhausted);
    EXPECT_GT(dir.EntryCount(), 0u);
  }
  EXPECT_EQ(dir.EntryCount(), 0u) << "tile files left behind after the failure";
}

TEST(TileFilesTest, MissingDirectoryIsNamed) {
  auto storage = LocalTileStorage();
  const Distributed d = PlanFandisk(2'000, 100'000);
  TileFiles files(*storage, "/nonexistent/pcm-tiles", 1, d.cloud.attributes(), 1);
  const Status status = files.Add(d.cloud, std::vector<int64_t>(d.cloud.size(), 0));
  EXPECT_EQ(status.code(), StatusCode::kNotFound) << status.ToString();
  EXPECT_NE(status.message().find("/nonexistent/pcm-tiles/tile-0.pts"), std::string::npos);
}

// A real full file system: a 256 KiB tmpfs, where the machine lets this process mount one.
TEST(TileFilesTest, RealTmpfsRunsFull) {
  ScratchDir dir;
  if (::mount("tmpfs", dir.path().c_str(), "tmpfs", 0, "size=256k") != 0) {
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno)
                 << "); the fault-injection test covers a full disk";
  }
  const Distributed d = PlanFandisk(50'000, 1'000);
  auto storage = LocalTileStorage();
  Status failed;
  {
    TileFiles files(*storage, dir.path(), d.plan.tiles.size(), d.cloud.attributes(), 8192);
    failed = AddInChunks(files, d, TilesOf(d), 1000, 1);
    if (failed.ok()) failed = files.Flush();
  }
  const size_t left = dir.EntryCount();
  ::umount(dir.path().c_str());
  EXPECT_EQ(failed.code(), StatusCode::kResourceExhausted) << failed.ToString();
  EXPECT_NE(failed.message().find("No space left"), std::string::npos) << failed.message();
  EXPECT_EQ(left, 0u) << "tile files left on the full tmpfs";
}

}  // namespace
}  // namespace pcm

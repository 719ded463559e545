// Passes 1-3 of the tiled engine: a source's cloud spilled, partitioned into nodes of the global
// octree and distributed to tile files; the small-cloud fast path; and what full disks, failing
// sources, unreadable spills and cancellation leave behind (nothing).
#include "core/tiles/tile_set.h"

#include <gtest/gtest.h>
#include <sys/mount.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "core/geometry/box.h"
#include "tests/support/models.h"
#include "tests/support/test_support.h"
#include "tests/tiles/fault_storage.h"

namespace pcm {
namespace {

using testing::FaultyStorage;
using testing::ScratchDir;

constexpr uint64_t kSeed = 13;

// A source over a batch in chunks of `chunk` points. Like the file readers, it fixes its origin
// on the first Next. Hooks: `error` instead of chunk `fail_at` (1-based; the source is then
// finished), and `on_chunk(k)` just before chunk k is returned.
class BatchSource final : public PointSource {
 public:
  BatchSource(const PointBatch& cloud, size_t chunk, bool declare_count = true)
      : cloud_(cloud), chunk_(chunk) {
    info_.format = "test";
    info_.attributes = cloud.attributes();
    if (declare_count) info_.point_count = cloud.size();
  }

  const CloudInfo& info() const override { return info_; }
  Result<PointBatch> Next() override {
    info_.origin = Vec3d(1000, -2000, 3000);
    if (!error.ok() && chunks_ + 1 >= fail_at) return error;
    PointBatch chunk(cloud_.attributes());
    const size_t end = std::min(cloud_.size(), next_ + chunk_);
    for (; next_ < end; ++next_) chunk.AppendFrom(cloud_, next_);
    if (chunk.empty()) return chunk;
    ++chunks_;
    if (on_chunk) on_chunk(chunks_);
    return chunk;
  }

  CloudInfo& mutable_info() { return info_; }

  Status error;
  uint64_t fail_at = 0;
  std::function<void(uint64_t)> on_chunk;

 private:
  const PointBatch& cloud_;
  size_t chunk_;
  size_t next_ = 0;
  uint64_t chunks_ = 0;
  CloudInfo info_;
};

// Fandisk sampled with face normals, sampled once per size.
const PointBatch& Fandisk(size_t points) {
  static std::map<size_t, PointBatch> cache;  // nodes stay put: references stay valid
  auto it = cache.find(points);
  if (it == cache.end()) {
    it = cache
             .emplace(points,
                      testing::SampleModel("fandisk.off", points, kSeed).samples.points.Clone())
             .first;
  }
  return it->second;
}

TileSetOptions Options(const ScratchDir& dir, uint64_t budget, Attributes attributes = {}) {
  TileSetOptions options;
  options.work_dir = dir.path();
  options.tile_budget = budget;
  options.attributes = attributes;
  return options;
}

using Record = std::array<float, 7>;  // x y z nx ny nz feature

Record RecordOf(const PointBatch& points, size_t i) {
  Record r{};
  for (int k = 0; k < 3; ++k) r[k] = points.positions()[i][k];
  if (points.has_normals()) {
    for (int k = 0; k < 3; ++k) r[3 + k] = points.normals()[i][k];
  }
  if (points.has_features()) r[6] = static_cast<float>(points.features()[i]);
  return r;
}

std::vector<Record> SortedRecords(const PointBatch& points) {
  std::vector<Record> records;
  records.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) records.push_back(RecordOf(points, i));
  std::sort(records.begin(), records.end());
  return records;
}

// Every tile read back, in order.
std::vector<PointBatch> ReadTiles(TileSet& set) {
  std::vector<PointBatch> tiles;
  for (size_t t = 0; t < set.tiles(); ++t) {
    Result<PointBatch> tile = set.Read(t);
    EXPECT_TRUE(tile.ok()) << "tile " << t << ": " << tile.status().ToString();
    tiles.push_back(tile.ok() ? std::move(tile).value() : PointBatch());
  }
  return tiles;
}

// A copy of `cloud` with only the planes of `attributes`.
PointBatch Planes(const PointBatch& cloud, Attributes attributes) {
  PointBatch out(attributes);
  out.AppendAll(cloud);
  return out;
}

PointBatch Concatenate(const std::vector<PointBatch>& tiles, Attributes attributes) {
  PointBatch all(attributes);
  for (const PointBatch& tile : tiles) all.AppendAll(tile);
  return all;
}

// A stream may declare more points than the process can have room for (a file's reader checks
// its count against the file's size; a stream has none): refused as RESOURCE_EXHAUSTED, not a
// std::bad_alloc that ends the process. (AddressSanitizer aborts on such a request instead of
// throwing, so the case is not run under it.)
#if defined(__SANITIZE_ADDRESS__)  // g++
#define PCM_UNDER_ASAN 1
#elif defined(__has_feature)  // clang
#if __has_feature(address_sanitizer)
#define PCM_UNDER_ASAN 1
#endif
#endif
TEST(TileSetTest, ADeclaredCountBeyondMemoryIsRefusedNotThrown) {
#if defined(PCM_UNDER_ASAN)
  GTEST_SKIP() << "AddressSanitizer aborts on a request this large";
#endif
  const PointBatch& cloud = Fandisk(2'000);
  ScratchDir dir;
  auto storage = LocalTileStorage();
  BatchSource source(cloud, 300);
  constexpr uint64_t kDeclared = uint64_t{1} << 52;  // 4.5e15 points: 54 PB of positions
  source.mutable_info().point_count = kDeclared;
  TileSetOptions options = Options(dir, cloud.size());
  options.in_memory_points = kDeclared;
  Result<TileSet> set = BuildTileSet(source, *storage, options, JobContext{});
  ASSERT_FALSE(set.ok());
  EXPECT_EQ(set.status().code(), StatusCode::kResourceExhausted) << set.status().ToString();
  EXPECT_NE(set.status().message().find(std::to_string(kDeclared) + " points"), std::string::npos)
      << set.status().message();
  EXPECT_EQ(dir.EntryCount(), 0u);
}

TEST(TileSetTest, SmallCloudStaysInMemoryAndWritesNothing) {
  const PointBatch& cloud = Fandisk(2'000);
  ScratchDir dir;
  auto storage = LocalTileStorage();
  BatchSource source(cloud, 300);
  Result<TileSet> set =
      BuildTileSet(source, *storage, Options(dir, cloud.size(), {.normals = true}), JobContext{});
  ASSERT_TRUE(set.ok()) << set.status().ToString();
  EXPECT_TRUE(set->in_memory());
  EXPECT_EQ(dir.EntryCount(), 0u);
  EXPECT_EQ(set->peak_bytes_on_disk(), 0u);
  EXPECT_EQ(set->points(), cloud.size());
  ASSERT_EQ(set->tiles(), 1u);
  EXPECT_EQ(set->plan().tiles[0].key, NodeKey());
  EXPECT_EQ(set->plan().tiles[0].points, cloud.size());
  EXPECT_EQ(set->plan().count_level, 0);
  const Box3f box = BoundingBox(cloud.positions());
  EXPECT_EQ(set->box().min, box.min);
  EXPECT_EQ(set->box().max, box.max);
  const Cube root = Cube::Around(box, OctreeOptions{}.margin);
  EXPECT_EQ(set->root().min, root.min);
  EXPECT_EQ(set->root().side, root.side);
  EXPECT_EQ(set->info().origin, Vec3d(1000, -2000, 3000)) << "info taken before the first Next";
  EXPECT_EQ(set->plan().TileOf(set->root(), cloud.positions()[0]), 0);

  Result<PointBatch> tile = set->Read(0);
  ASSERT_TRUE(tile.ok()) << tile.status().ToString();
  ASSERT_EQ(tile->size(), cloud.size());
  ASSERT_TRUE(tile->has_normals());
  for (size_t i = 0; i < cloud.size(); ++i) {
    ASSERT_EQ(tile->positions()[i], cloud.positions()[i]) << i;
    ASSERT_EQ(tile->normals()[i], cloud.normals()[i]) << i;
  }
  EXPECT_EQ(set->Read(0).status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(set->Read(1).status().code(), StatusCode::kOutOfRange);
}

TEST(TileSetTest, OnePointOverTheBudgetIsTiled) {
  const PointBatch& cloud = Fandisk(2'000);
  ScratchDir dir;
  auto storage = LocalTileStorage();
  for (const bool declare : {true, false}) {
    BatchSource source(cloud, 300, declare);
    Result<TileSet> set =
        BuildTileSet(source, *storage, Options(dir, cloud.size() - 1), JobContext{});
    ASSERT_TRUE(set.ok()) << set.status().ToString();
    EXPECT_FALSE(set->in_memory());
    EXPECT_GT(set->tiles(), 1u);
    EXPECT_EQ(dir.EntryCount(), set->tiles()) << "one file a tile, the spill removed";
    EXPECT_EQ(SortedRecords(Concatenate(ReadTiles(*set), {})), SortedRecords(Planes(cloud, {})));
  }
  EXPECT_EQ(dir.EntryCount(), 0u);
}

// Far outliers set aside: the tiles, count and box those of the cloud without them, point for
// point, in memory and spilled; asked for only (the default keeps every point).
TEST(TileSetTest, OutliersSetAsideLeaveTheTilesOfTheCloudWithoutThem) {
  const PointBatch& cloud = Fandisk(20'000);
  PointBatch with(cloud.attributes());
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (i == 5'000) with.Append(Vec3f(0, 0, 1e7f));
    if (i == 9'000) with.Append(Vec3f(-3e8f, 0, 0));
    with.AppendFrom(cloud, i);
  }
  ScratchDir dir, clean_dir;
  auto storage = LocalTileStorage();
  for (const uint64_t budget : {uint64_t{30'000}, uint64_t{1'000}}) {
    TileSetOptions options = Options(dir, budget);
    options.set_aside_outliers = true;
    BatchSource source(with, 4'000);
    Result<TileSet> set = BuildTileSet(source, *storage, options, JobContext{});
    options.work_dir = clean_dir.path();
    BatchSource clean_source(cloud, 4'000);
    Result<TileSet> clean = BuildTileSet(clean_source, *storage, options, JobContext{});
    ASSERT_TRUE(clean.ok() && set.ok()) << set.status().ToString();
    EXPECT_EQ(set->in_memory(), budget > with.size()) << budget;
    EXPECT_EQ(clean->outliers(), 0u);
    EXPECT_EQ(set->outliers(), 2u);
    EXPECT_EQ(set->points(), cloud.size());
    EXPECT_EQ(set->box().min, clean->box().min);
    EXPECT_EQ(set->box().max, clean->box().max);
    ASSERT_EQ(set->tiles(), clean->tiles());
    const std::vector<PointBatch> tiles = ReadTiles(*set), clean_tiles = ReadTiles(*clean);
    for (size_t t = 0; t < tiles.size(); ++t) {
      ASSERT_EQ(set->plan().tiles[t].key, clean->plan().tiles[t].key) << "tile " << t;
      ASSERT_EQ(tiles[t].size(), clean_tiles[t].size()) << "tile " << t;
      for (size_t i = 0; i < tiles[t].size(); ++i) {
        ASSERT_EQ(tiles[t].positions()[i], clean_tiles[t].positions()[i]) << "tile " << t;
      }
    }
  }
  BatchSource source(with, 4'000);
  Result<TileSet> kept = BuildTileSet(source, *storage, Options(dir, 1'000), JobContext{});
  ASSERT_TRUE(kept.ok()) << kept.status().ToString();
  EXPECT_EQ(kept->outliers(), 0u);
  EXPECT_EQ(kept->points(), with.size());
}

struct TiledRun {
  TilePlan plan;
  std::vector<PointBatch> tiles;
  uint64_t peak = 0;
};

// Fandisk at 200 k points in tiles of at most 3,000: hundreds of tiles.
TiledRun CheckTiledRun(size_t source_chunk, size_t read_chunk) {
  const PointBatch& cloud = Fandisk(200'000);
  ScratchDir dir;
  auto storage = LocalTileStorage();
  TiledRun run;
  {
    BatchSource source(cloud, source_chunk);
    TileSetOptions options = Options(dir, 3'000);
    options.chunk_points = read_chunk;
    Result<TileSet> built = BuildTileSet(source, *storage, options, JobContext{});
    EXPECT_TRUE(built.ok()) << built.status().ToString();
    if (!built.ok()) return run;
    TileSet set = std::move(built).value();  // move-only, and still owns its files
    EXPECT_FALSE(set.in_memory());
    EXPECT_EQ(set.points(), cloud.size());
    EXPECT_EQ(set.info().origin, Vec3d(1000, -2000, 3000));
    const Cube root = Cube::Around(BoundingBox(cloud.positions()), OctreeOptions{}.margin);
    EXPECT_EQ(set.root().min, root.min);
    EXPECT_EQ(set.root().side, root.side);
    EXPECT_EQ(dir.EntryCount(), set.tiles()) << "one file a tile, the spill removed";

    run.plan = set.plan();
    run.peak = set.peak_bytes_on_disk();
    run.tiles = ReadTiles(set);
    for (size_t t = 0; t < set.tiles(); ++t) {
      const NodeKey key = set.plan().tiles[t].key;
      EXPECT_EQ(run.tiles[t].size(), set.plan().tiles[t].points) << "tile " << t;
      size_t outside = 0;
      for (const Vec3f& p : run.tiles[t].positions())
        outside += root.CellOf(p, key.level()) != key.cell();
      EXPECT_EQ(outside, 0u) << "points of tile " << t << " outside its node's cell";
    }
    set.Release(0);
    EXPECT_EQ(dir.EntryCount(), set.tiles() - 1);
    EXPECT_EQ(set.Read(0).status().code(), StatusCode::kFailedPrecondition);
  }
  EXPECT_EQ(dir.EntryCount(), 0u) << "files left after the TileSet was destroyed";
  return run;
}

TEST(TileSetTest, TilesPartitionTheCloudWhateverTheChunking) {
  const PointBatch& cloud = Fandisk(200'000);
  const TiledRun a = CheckTiledRun(1'000, size_t{1} << 16);
  const TiledRun b = CheckTiledRun(65'536, 7'000);
  std::printf(
      "seed %lu: %zu tiles at count level %d, %lu oversized; peak on disk %lu bytes "
      "(%.2f x the %zu bytes of records)\n",
      static_cast<unsigned long>(kSeed), a.plan.tiles.size(), a.plan.count_level,
      static_cast<unsigned long>(a.plan.oversized), static_cast<unsigned long>(a.peak),
      static_cast<double>(a.peak) / static_cast<double>(cloud.size() * 12), cloud.size() * 12);
  EXPECT_GT(a.plan.tiles.size(), 100u);
  EXPECT_GE(a.peak, cloud.size() * 12);
  EXPECT_LE(a.peak, 2 * cloud.size() * 12);

  // Every point in exactly one tile.
  EXPECT_EQ(SortedRecords(Concatenate(a.tiles, {})), SortedRecords(Planes(cloud, {})));
  uint64_t sum = 0;
  for (size_t t = 0; t < a.plan.tiles.size(); ++t) {
    EXPECT_LE(a.plan.tiles[t].points, 3'000u) << "tile " << t;
    sum += a.plan.tiles[t].points;
    if (t > 0) {
      EXPECT_LE(a.plan.tiles[t - 1].key.MortonEnd(), a.plan.tiles[t].key.MortonBegin());
    }
  }
  EXPECT_EQ(sum, cloud.size());

  // The same plan and the same tiles, point for point, from other chunk sizes.
  EXPECT_EQ(b.peak, a.peak);
  ASSERT_EQ(b.plan.tiles.size(), a.plan.tiles.size());
  for (size_t t = 0; t < a.plan.tiles.size(); ++t) {
    ASSERT_EQ(b.plan.tiles[t].key, a.plan.tiles[t].key) << "tile " << t;
    ASSERT_EQ(b.plan.tiles[t].points, a.plan.tiles[t].points) << "tile " << t;
    for (size_t i = 0; i < a.tiles[t].size(); ++i) {
      ASSERT_EQ(b.tiles[t].positions()[i], a.tiles[t].positions()[i]) << "tile " << t;
    }
  }
}

PointBatch WithFeatures(const PointBatch& cloud) {
  PointBatch out(Attributes{.normals = true, .features = true});
  out.Reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    out.Append(cloud.positions()[i], cloud.normals()[i], static_cast<Feature>(i % kFeatureCount));
  }
  return out;
}

TEST(TileSetTest, NormalsAndFeaturesRoundTripWhenAsked) {
  const PointBatch cloud = WithFeatures(Fandisk(30'000));
  ScratchDir dir;
  auto storage = LocalTileStorage();
  struct Case {
    Attributes asked, source, kept;
  };
  const Case cases[] = {
      {{.normals = true, .features = true},
       {.normals = true, .features = true},
       {.normals = true, .features = true}},
      {{.normals = true}, {.normals = true, .features = true}, {.normals = true}},
      {{.normals = true, .features = true}, {.normals = true}, {.normals = true}},
      {{}, {.normals = true, .features = true}, {}},
  };
  for (const Case& c : cases) {
    const PointBatch input = Planes(cloud, c.source);
    for (const uint64_t budget : {uint64_t{1'000}, uint64_t{100'000}}) {
      SCOPED_TRACE("budget " + std::to_string(budget) + ", normals " +
                   std::to_string(c.asked.normals) + " features " +
                   std::to_string(c.asked.features) + " of source " +
                   std::to_string(c.source.normals) + std::to_string(c.source.features));
      BatchSource source(input, 4'096);
      Result<TileSet> set = BuildTileSet(source, *storage, Options(dir, budget, c.asked), {});
      ASSERT_TRUE(set.ok()) << set.status().ToString();
      EXPECT_EQ(set->in_memory(), budget > cloud.size());
      EXPECT_EQ(set->attributes(), c.kept);
      const std::vector<PointBatch> tiles = ReadTiles(*set);
      for (const PointBatch& tile : tiles) ASSERT_EQ(tile.attributes(), c.kept);
      EXPECT_EQ(SortedRecords(Concatenate(tiles, c.kept)), SortedRecords(Planes(input, c.kept)));
    }
  }
  EXPECT_EQ(dir.EntryCount(), 0u);
}

// 200 k points with normals: 4.8 MB of records, spilled in a 4 MiB append and a 0.6 MB one.
// A refinement round's output in two runs gives the tiles its spill would: the same plan, box,
// root and points per tile, with nothing spilled again.
TEST(TileSetTest, TilesFromSpillRunsEqualTilesFromTheirSource) {
  const Attributes tagged{.normals = true};
  const PointBatch cloud = Planes(Fandisk(20'000), tagged);
  ScratchDir dir;
  auto storage = LocalTileStorage();
  PointBatch first(tagged), second(tagged);
  for (size_t i = 0; i < cloud.size(); ++i) (i < 7'000 ? first : second).AppendFrom(cloud, i);
  SpillFile a(*storage, dir.path() / "a.pts", tagged), b(*storage, dir.path() / "b.pts", tagged);
  ASSERT_TRUE(a.Add(first).ok() && a.Finish().ok() && b.Add(second).ok() && b.Finish().ok());
  TileSetOptions options = Options(dir, 1'000, tagged);
  options.root_shift = 0.01;
  BatchSource source(cloud, 900);
  Result<TileSet> spilled = BuildTileSet(source, *storage, options, JobContext{});
  ASSERT_TRUE(spilled.ok()) << spilled.status().ToString();
  ScratchDir other;  // tile files have fixed names: one set a directory
  options.work_dir = other.path();
  Result<TileSet> runs = BuildTileSetFromRuns({&a, &b}, BoundingBox(cloud.positions()),
                                              source.info(), *storage, options, JobContext{});
  ASSERT_TRUE(runs.ok()) << runs.status().ToString();
  ASSERT_GT(runs->tiles(), 10u);
  ASSERT_EQ(runs->tiles(), spilled->tiles());
  EXPECT_EQ(runs->root().min, spilled->root().min);
  EXPECT_EQ(runs->root().side, spilled->root().side);
  EXPECT_EQ(runs->peak_bytes_on_disk(), spilled->peak_bytes_on_disk() - a.bytes() - b.bytes())
      << "the runs are not spilled again";
  for (size_t t = 0; t < runs->tiles(); ++t) {
    ASSERT_EQ(runs->plan().tiles[t].key, spilled->plan().tiles[t].key) << t;
    auto mine = runs->Read(t), theirs = spilled->Read(t);
    ASSERT_TRUE(mine.ok() && theirs.ok());
    ASSERT_EQ(mine->size(), theirs->size()) << t;
    for (size_t i = 0; i < mine->size(); ++i) {
      ASSERT_EQ(mine->positions()[i], theirs->positions()[i]) << t << " " << i;
      ASSERT_EQ(mine->normals()[i], theirs->normals()[i]) << t << " " << i;
    }
  }
}

TEST(TileSetTest, FullDiskIsResourceExhaustedNamingTheFileAndLeavesNothing) {
  const PointBatch& cloud = Fandisk(200'000);
  const uint64_t spill_bytes = cloud.size() * 24;
  struct Case {
    uint64_t capacity;
    const char* file;
  };
  const Case cases[] = {
      {0, "spill.pts"},                          // the first spill append
      {1 << 20, "spill.pts"},                    // torn first append
      {4'500'000, "spill.pts"},                  // the second spill append
      {spill_bytes, "tile-"},                    // the first tile write
      {spill_bytes + spill_bytes / 3, "tile-"},  // part way through distributing
      {2 * spill_bytes - 1, "tile-"},            // the last flush
  };
  for (const Case& c : cases) {
    SCOPED_TRACE("capacity " + std::to_string(c.capacity));
    ScratchDir dir;
    FaultyStorage storage(c.capacity);
    BatchSource source(cloud, 10'000);
    TileSetOptions options = Options(dir, 3'000, {.normals = true});
    options.distribute_buffer_bytes = 1 << 18;
    const Result<TileSet> set = BuildTileSet(source, storage, options, JobContext{});
    ASSERT_EQ(set.status().code(), StatusCode::kResourceExhausted) << set.status().ToString();
    EXPECT_NE(set.status().message().find(c.file), std::string::npos) << set.status().message();
    EXPECT_NE(set.status().message().find(dir.path().string()), std::string::npos);
    EXPECT_GT(storage.appends(), 0u);
    EXPECT_EQ(dir.EntryCount(), 0u) << "files left after a full disk";
  }
}

// A real full file system, where the machine lets this process mount a tmpfs: too small for the
// spill, then big enough for the spill but not the tiles as well.
TEST(TileSetTest, RealTmpfsRunsFull) {
  const PointBatch& cloud = Fandisk(200'000);  // 2.4 MB of positions
  struct Case {
    const char* size;
    const char* file;
  };
  for (const Case c : {Case{"size=1m", "spill.pts"}, Case{"size=3m", "tile-"}}) {
    const char* size = c.size;
    SCOPED_TRACE(size);
    ScratchDir dir;
    if (::mount("tmpfs", dir.path().c_str(), "tmpfs", 0, size) != 0) {
      GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno)
                   << "); the fault-injection test covers a full disk";
    }
    auto storage = LocalTileStorage();
    BatchSource source(cloud, 10'000);
    Status status = BuildTileSet(source, *storage, Options(dir, 3'000), JobContext{}).status();
    const size_t left = dir.EntryCount();
    ::umount(dir.path().c_str());
    EXPECT_EQ(status.code(), StatusCode::kResourceExhausted) << status.ToString();
    EXPECT_NE(status.message().find("No space left"), std::string::npos) << status.message();
    EXPECT_NE(status.message().find(c.file), std::string::npos) << status.message();
    EXPECT_EQ(left, 0u) << "files left on the full tmpfs";
  }
}

TEST(TileSetTest, UnreadableSpillIsReportedAndLeavesNothing) {
  const PointBatch& cloud = Fandisk(50'000);
  // Pass 2 reads the spill in 7 chunks of 8 k points, pass 3 in 7 more.
  for (const uint64_t good_reads : {0, 3, 7, 10}) {
    SCOPED_TRACE("after " + std::to_string(good_reads) + " good reads");
    ScratchDir dir;
    FaultyStorage storage;
    const Status error(StatusCode::kDataLoss,
                       (dir.path() / "spill.pts").string() + ": cannot read: Input/output error");
    storage.FailRangeReadsAfter(good_reads, error);
    BatchSource source(cloud, 5'000);
    TileSetOptions options = Options(dir, 1'000);
    options.chunk_points = 8'192;
    options.distribute_buffer_bytes = 1 << 16;
    const Status status = BuildTileSet(source, storage, options, JobContext{}).status();
    EXPECT_EQ(status.code(), error.code());
    EXPECT_EQ(status.message(), error.message());
    EXPECT_EQ(storage.range_reads(), good_reads + 1);
    EXPECT_EQ(dir.EntryCount(), 0u);
  }
}

TEST(TileSetTest, SourceErrorsAreReturnedUnchangedAndLeaveNothing) {
  const PointBatch& cloud = Fandisk(200'000);
  const Status error(StatusCode::kInvalidArgument,
                     "cloud.ply: vertex 123456 (byte 1975327): coordinate is not finite");
  // After 3 chunks of 1,000 (in memory), after 190 (4.56 MB spilled: one append written).
  for (const uint64_t fail_at : {4, 191}) {
    SCOPED_TRACE("error instead of chunk " + std::to_string(fail_at));
    ScratchDir dir;
    FaultyStorage storage;
    BatchSource source(cloud, 1'000);
    source.error = error;
    source.fail_at = fail_at;
    const Status status =
        BuildTileSet(source, storage, Options(dir, 3'000, {.normals = true}), {}).status();
    EXPECT_EQ(status.code(), error.code());
    EXPECT_EQ(status.message(), error.message());
    EXPECT_EQ(storage.appends(), fail_at > 100 ? 1u : 0u);
    EXPECT_EQ(dir.EntryCount(), 0u);
  }
}

TEST(TileSetTest, CancellationIsCancelledAndLeavesNothing) {
  const PointBatch& cloud = Fandisk(50'000);
  enum class When { kBefore, kFirstChunk, kSpilling, kPartition, kDistribute };
  for (const When when :
       {When::kBefore, When::kFirstChunk, When::kSpilling, When::kPartition, When::kDistribute}) {
    SCOPED_TRACE("case " + std::to_string(static_cast<int>(when)));
    ScratchDir dir;
    FaultyStorage storage;
    std::atomic<bool> cancelled = when == When::kBefore;
    BatchSource source(cloud, 1'000, /*declare_count=*/when != When::kFirstChunk);
    source.on_chunk = [&](uint64_t chunk) {
      if ((when == When::kFirstChunk && chunk == 1) || (when == When::kSpilling && chunk == 20)) {
        cancelled = true;
      }
    };
    JobContext context;
    context.cancelled = &cancelled;
    context.on_progress = [&](const Progress& progress) {
      if ((when == When::kPartition && progress.phase == Phase::kPartition) ||
          (when == When::kDistribute && progress.phase == Phase::kDistribute)) {
        cancelled = true;
      }
    };
    TileSetOptions options = Options(dir, 1'000);
    options.chunk_points = 4'096;
    options.distribute_buffer_bytes = 1 << 12;
    const Status status = BuildTileSet(source, storage, options, context).status();
    EXPECT_EQ(status.code(), StatusCode::kCancelled) << status.ToString();
    EXPECT_EQ(dir.EntryCount(), 0u);
    if (when == When::kDistribute) {
      EXPECT_GT(storage.appends(), 1u) << "tile files were written";
    }
  }
}

TEST(TileSetTest, EmptySourceIsInvalidArgument) {
  const PointBatch empty;
  ScratchDir dir;
  FaultyStorage storage;
  for (const uint64_t declared : {0, 1'000'000}) {  // in memory, and straight to the spill
    BatchSource source(empty, 100);
    source.mutable_info().point_count = declared;
    const Status status = BuildTileSet(source, storage, Options(dir, 1'000), {}).status();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << status.ToString();
    EXPECT_EQ(status.message(), "the cloud has no points");
    EXPECT_EQ(dir.EntryCount(), 0u);
  }
}

TEST(TileSetTest, NonFiniteBoxAndBadOptionsAreInvalidArgument) {
  PointBatch cloud = Fandisk(5'000).Clone();
  cloud.positions()[4'321].y() = std::numeric_limits<float>::infinity();
  ScratchDir dir;
  FaultyStorage storage;
  for (const uint64_t budget : {uint64_t{1'000}, uint64_t{10'000}}) {
    BatchSource source(cloud, 1'000);
    const Status status = BuildTileSet(source, storage, Options(dir, budget), {}).status();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << status.ToString();
    EXPECT_NE(status.message().find("not finite"), std::string::npos) << status.message();
    EXPECT_EQ(dir.EntryCount(), 0u);
  }
  BatchSource source(cloud, 1'000);
  EXPECT_EQ(BuildTileSet(source, storage, Options(dir, 0), {}).status().code(),
            StatusCode::kInvalidArgument);
  TileSetOptions options = Options(dir, 1'000);
  options.chunk_points = 0;
  EXPECT_EQ(BuildTileSet(source, storage, options, {}).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(TileSetTest, MissingWorkDirIsNamed) {
  const PointBatch& cloud = Fandisk(5'000);
  auto storage = LocalTileStorage();
  BatchSource source(cloud, 1'000);
  TileSetOptions options;
  options.work_dir = "/nonexistent/pcm-job";
  options.tile_budget = 1'000;
  const Status status = BuildTileSet(source, *storage, options, {}).status();
  EXPECT_EQ(status.code(), StatusCode::kNotFound) << status.ToString();
  EXPECT_NE(status.message().find("/nonexistent/pcm-job/spill.pts"), std::string::npos);
}

TEST(TileSetTest, ProgressIsReportedAFewHundredTimesAtMostPerPass) {
  const PointBatch& cloud = Fandisk(200'000);
  for (const bool declare : {true, false}) {
    SCOPED_TRACE(declare ? "declared count" : "no declared count");
    ScratchDir dir;
    auto storage = LocalTileStorage();
    BatchSource source(cloud, 500, declare);
    std::vector<Progress> reports;
    JobContext context;
    context.on_progress = [&](const Progress& p) { reports.push_back(p); };
    TileSetOptions options = Options(dir, 3'000);
    options.chunk_points = 1'000;
    ASSERT_TRUE(BuildTileSet(source, *storage, options, context).ok());
    for (const Phase phase : {Phase::kSpill, Phase::kPartition, Phase::kDistribute}) {
      std::vector<Progress> of_phase;
      for (const Progress& p : reports) {
        if (p.phase == phase) of_phase.push_back(p);
      }
      SCOPED_TRACE(PhaseName(phase));
      ASSERT_FALSE(of_phase.empty());
      std::printf("%s, %s: %zu reports\n", declare ? "declared" : "undeclared", PhaseName(phase),
                  of_phase.size());
      EXPECT_LE(of_phase.size(), 300u);
      EXPECT_EQ(of_phase.back().done, cloud.size());
      const uint64_t total = phase == Phase::kSpill && !declare ? 0 : cloud.size();
      for (size_t i = 0; i < of_phase.size(); ++i) {
        EXPECT_EQ(of_phase[i].total, total);
        if (i > 0) {
          EXPECT_GE(of_phase[i].done, of_phase[i - 1].done);
        }
      }
    }
    // The phases in order.
    for (size_t i = 1; i < reports.size(); ++i) {
      EXPECT_GE(static_cast<int>(reports[i].phase), static_cast<int>(reports[i - 1].phase));
    }
  }
}

}  // namespace
}  // namespace pcm

// RunRefineJob through the tiled engine: compact clouds of the bunny and fandisk (simplified from
// 1 M sampled points) refined back to 1 M points, in hundreds of tiles on disk round after round,
// give the in-memory job's bytes; and whatever happens the job's directory goes with it.
#include <algorithm>
#include <array>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "core/io/point_file.h"
#include "core/pipeline/refine_job.h"
#include "core/pipeline/simplify_job.h"
#include "tests/pipeline/job_files.h"
#include "tests/support/models.h"
#include "tests/support/test_support.h"
#include "tests/tiles/fault_storage.h"

namespace pcm {
namespace {

using testing::EntriesIn;
using testing::PlySink;

std::string Slurp(const std::string& path) { return testing::ReadFileBytes(path); }

class TiledRefineJobTest : public ::testing::Test {
 protected:
  // The compact cloud of `model` sampled at 1 M points, simplified at 10 %, and its refinement
  // back to 1 M points in memory.
  struct Case {
    std::string compact;
    std::string whole;
  };

  static void SetUpTestSuite() {
    dir_ = new testing::ScratchDir();
    for (const char* model : {"bunny.off", "fandisk.off"}) {
      Case c;
      const std::string dense = dir_->File(std::string(model) + "-1m.ply");
      ASSERT_TRUE(
          WritePlyFile(dense, testing::SampleModel(model, 1'000'000, 7).samples.points).ok());
      c.compact = dir_->File(std::string(model) + "-compact.ply");
      auto source = OpenPointFile(dense, ReadOptions{.read_normals = false});
      ASSERT_TRUE(source.ok());
      auto simplified = RunSimplifyJob(**source, PlySink(c.compact), SimplifyOptions{.rate = 0.1});
      ASSERT_TRUE(simplified.ok()) << simplified.status().ToString();
      c.whole = dir_->File(std::string(model) + "-whole.ply");
      auto whole = Run(c.compact, c.whole, EngineOptions{});
      ASSERT_TRUE(whole.ok()) << whole.status().ToString();
      ASSERT_EQ(whole->tiles, 1u);
      ASSERT_EQ(whole->stats.output_points, 1'000'000u);
      cases_[model] = c;
    }
  }
  static void TearDownTestSuite() { delete dir_; }

  static Result<RefineJobSummary> Run(const std::string& input, const std::string& output,
                                      const EngineOptions& engine, const JobContext& context = {}) {
    auto source = OpenPointFile(input, ReadOptions{});
    if (!source.ok()) return source.status();
    RefineOptions options;
    options.rate = 1.0;  // back to the original's count, which the compact file records
    return RunRefineJob(**source, PlySink(output), options, context, engine);
  }

  // Tiles of at most 2000 points: hundreds of them in every round.
  static EngineOptions Tiled(const std::filesystem::path& work, TileStorage* storage = nullptr) {
    EngineOptions engine;
    engine.tile_budget = 2000;
    engine.work_dir = work;
    engine.storage = storage;
    return engine;
  }

  static testing::ScratchDir* dir_;
  static std::map<std::string, Case> cases_;
};

testing::ScratchDir* TiledRefineJobTest::dir_ = nullptr;
std::map<std::string, TiledRefineJobTest::Case> TiledRefineJobTest::cases_;

TEST_F(TiledRefineJobTest, HundredsOfTilesOnDiskGiveTheInMemoryBytes) {
  const std::filesystem::path work = dir_->File("work");
  std::filesystem::create_directories(work);
  for (const auto& [model, c] : cases_) {
    for (int threads : {1, 2}) {
      const std::string output = dir_->File("tiled.ply");
      JobContext context;
      context.threads = threads;
      auto summary = Run(c.compact, output, Tiled(work), context);
      ASSERT_TRUE(summary.ok()) << model << ": " << summary.status().ToString();
      std::printf("%s, %d threads: %zu rounds, up to %zu tiles, %.2f s\n", model.c_str(), threads,
                  summary->stats.rounds.size(), summary->tiles, summary->seconds_total);
      EXPECT_GE(summary->tiles, 100u) << model;
      EXPECT_GE(summary->stats.rounds.size(), 2u) << model << ": a round that cuts its spokes";
      EXPECT_EQ(summary->stats.output_points, 1'000'000u) << model;
      EXPECT_TRUE(Slurp(output) == Slurp(c.whole)) << model << ", " << threads << " threads";
      EXPECT_EQ(EntriesIn(work), 0u) << "the job's directory is removed";
    }
  }
}

TEST_F(TiledRefineJobTest, AFullDiskEndsTheJobNamingTheFileAndLeavesNothing) {
  const std::filesystem::path work = dir_->File("work-full");
  std::filesystem::create_directories(work);
  const Case& c = cases_.at("bunny.off");
  // The compact input is 2.5 MB as records: while tiling it, in the first round, in the second.
  for (uint64_t capacity : {1'000'000ull, 12'000'000ull, 40'000'000ull}) {
    testing::FaultyStorage full(capacity);
    const std::string output = dir_->File("full.ply");
    auto summary = Run(c.compact, output, Tiled(work, &full));
    testing::ExpectEndedCleanly(summary.status(), StatusCode::kResourceExhausted, work, output,
                                "capacity " + std::to_string(capacity));
  }
}

TEST_F(TiledRefineJobTest, CancellingInAnyPassLeavesNothing) {
  const std::filesystem::path work = dir_->File("work-cancel");
  std::filesystem::create_directories(work);
  const Case& c = cases_.at("fandisk.off");
  for (Phase phase : {Phase::kDistribute, Phase::kBuild, Phase::kAnalyze, Phase::kRefine}) {
    std::atomic<bool> cancelled{false};
    JobContext context;
    context.cancelled = &cancelled;
    context.on_progress = [&](const Progress& p) {
      if (p.phase == phase) cancelled = true;
    };
    const std::string output = dir_->File("cancelled.ply");
    auto summary = Run(c.compact, output, Tiled(work), context);
    testing::ExpectEndedCleanly(summary.status(), StatusCode::kCancelled, work, output,
                                PhaseName(phase));
  }
}

// Clouds that stress the tiling and the cut across tiles: a grid (whose spokes tie in length, so
// the cut splits ties between tiles), heavy duplication, identical points, a single point.
TEST_F(TiledRefineJobTest, DegenerateCloudsGiveTheInMemoryBytesWhenTiled) {
  const std::filesystem::path work = dir_->File("work-degenerate");
  std::filesystem::create_directories(work);
  const Vec3f up(0, 0, 1);
  std::map<std::string, PointBatch> clouds;
  PointBatch& grid = clouds["grid"];
  grid = PointBatch(Attributes{.normals = true});
  for (int i = 0; i < 40'000; ++i) grid.Append(Vec3f(float(i % 200), float(i / 200), 5), up);
  PointBatch& twice = clouds["duplicates"];
  twice = PointBatch(Attributes{.normals = true});
  for (int k = 0; k < 2; ++k) {
    for (int i = 0; i < 10'000; ++i) twice.Append(Vec3f(float(i % 100), float(i / 100), 0), up);
  }
  PointBatch& equal = clouds["all equal"];
  equal = PointBatch(Attributes{.normals = true});
  for (int i = 0; i < 5'000; ++i) equal.Append(Vec3f(1.5f, -2, 3), up);
  PointBatch& one = clouds["one point"];
  one = PointBatch(Attributes{.normals = true});
  one.Append(Vec3f(4, 5, 6), up);
  for (const auto& [name, cloud] : clouds) {
    const std::string input = dir_->File("degenerate.ply");
    ASSERT_TRUE(WritePlyFile(input, cloud).ok());
    const std::string whole = dir_->File("degenerate-whole.ply");
    const std::string tiled = dir_->File("degenerate-tiled.ply");
    RefineOptions options;
    options.factor = 2.5;  // the first round already has more spokes than it needs
    auto run = [&](const std::string& output, const EngineOptions& engine) {
      auto source = OpenPointFile(input, ReadOptions{});
      EXPECT_TRUE(source.ok());
      return RunRefineJob(**source, PlySink(output), options, {}, engine);
    };
    auto in_memory = run(whole, EngineOptions{});
    ASSERT_TRUE(in_memory.ok()) << name << ": " << in_memory.status().ToString();
    auto on_disk = run(tiled, Tiled(work));
    ASSERT_TRUE(on_disk.ok()) << name << ": " << on_disk.status().ToString();
    std::printf("%s: %zu points in up to %zu tiles -> %llu\n", name.c_str(), cloud.size(),
                on_disk->tiles, static_cast<unsigned long long>(on_disk->stats.output_points));
    EXPECT_EQ(on_disk->stats.output_points, in_memory->stats.output_points) << name;
    if (name == "grid") {
      EXPECT_GE(on_disk->tiles, 10u);
    }
    EXPECT_TRUE(Slurp(tiled) == Slurp(whole)) << name;
    EXPECT_EQ(EntriesIn(work), 0u) << name;
  }
}

// Factor 1 asks for the input itself: a tiled input comes back whole, in tile order.
TEST_F(TiledRefineJobTest, FactorOneCopiesATiledInput) {
  const std::filesystem::path work = dir_->File("work-copy");
  std::filesystem::create_directories(work);
  const std::string& compact = cases_.at("fandisk.off").compact;
  const std::string output = dir_->File("copy.ply");
  auto source = OpenPointFile(compact, ReadOptions{});
  ASSERT_TRUE(source.ok());
  RefineOptions options;
  options.factor = 1;
  auto summary = RunRefineJob(**source, PlySink(output), options, {}, Tiled(work));
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_TRUE(summary->stats.rounds.empty());
  auto in = ReadPointFile(compact, ReadOptions{});
  auto out = ReadPointFile(output, ReadOptions{});
  ASSERT_TRUE(in.ok() && out.ok());
  ASSERT_EQ(out->size(), in->size());
  auto sorted = [](const PointBatch& b) {
    std::vector<std::array<float, 7>> records;
    for (size_t i = 0; i < b.size(); ++i) {
      const Vec3f p = b.positions()[i], n = b.normals()[i];
      records.push_back({p.x(), p.y(), p.z(), n.x(), n.y(), n.z(), float(b.features()[i])});
    }
    std::sort(records.begin(), records.end());
    return records;
  };
  EXPECT_TRUE(sorted(*out) == sorted(*in)) << "the same points, normals and tags";
  EXPECT_EQ(EntriesIn(work), 0u);
}

// The compact bunny moved to georeferenced coordinates (x ≈ 500 000 m), refined in tiles, gives
// the moved result of the unmoved one: with its first point at 0, the reader takes the move as
// the origin, so the offsets, every choice and the written points are the unmoved ones, up to
// the double rounding of the written coordinates.
TEST_F(TiledRefineJobTest, AMovedCloudRefinedInTilesGivesTheMovedResult) {
  const std::filesystem::path work = dir_->File("work-moved");
  std::filesystem::create_directories(work);
  auto compact = ReadPointFile(cases_.at("bunny.off").compact, ReadOptions{});
  ASSERT_TRUE(compact.ok()) << compact.status().ToString();
  PointBatch cloud = std::move(*compact);
  const Vec3f first = cloud.positions()[0];
  for (Vec3f& p : cloud.positions()) p -= first;
  const Vec3d shift(500'000, 4'500'000, 100);
  const std::string here = dir_->File("here.ply"), there = dir_->File("there.ply");
  ASSERT_TRUE(WritePlyFile(here, cloud).ok());
  ASSERT_TRUE(WritePlyFile(there, cloud, {}, shift).ok());
  RefineOptions options;
  options.factor = 4;
  auto refine = [&](const std::string& input, const std::string& output, Vec3d& origin) {
    auto source = OpenPointFile(input, ReadOptions{});
    EXPECT_TRUE(source.ok());
    auto summary = RunRefineJob(**source, PlySink(output), options, {}, Tiled(work));
    EXPECT_TRUE(summary.ok()) << summary.status().ToString();
    EXPECT_GT(summary.ok() ? summary->tiles : 0, 10u);
    auto read = ReadPointFile(output, ReadOptions{}, &origin);
    EXPECT_TRUE(read.ok()) << read.status().ToString();
    return read.ok() ? std::move(*read) : PointBatch();
  };
  Vec3d here_origin, there_origin;
  const PointBatch near = refine(here, dir_->File("here-out.ply"), here_origin);
  const PointBatch far = refine(there, dir_->File("there-out.ply"), there_origin);
  EXPECT_EQ(here_origin, Vec3d::Zero());
  EXPECT_EQ(there_origin, shift);
  ASSERT_EQ(near.size(), 4 * cloud.size());
  ASSERT_EQ(far.size(), near.size());
  for (size_t i = 0; i < near.size(); ++i) {
    ASSERT_LT((near.positions()[i] - far.positions()[i]).cwiseAbs().maxCoeff(), 1e-8f) << i;
    ASSERT_EQ(near.normals()[i], far.normals()[i]) << i;
    ASSERT_EQ(near.features()[i], far.features()[i]) << i;
  }
  EXPECT_EQ(EntriesIn(work), 0u);
}

// A normal that is not unit length is refused naming the point's index in the input (the
// message named its coordinates only), as the input is read.
TEST(RefineJobInputTest, ANonUnitNormalIsNamedByItsIndex) {
  testing::ScratchDir dir;
  PointBatch cloud({.normals = true});
  for (int i = 0; i < 2'000; ++i) {
    cloud.Append(Vec3f(float(i % 40), float(i / 40), 0), Vec3f(0, 0, i == 777 ? 2.0f : 1.0f));
  }
  const std::string input = dir.File("normals.ply"), output = dir.File("out.ply");
  ASSERT_TRUE(WritePlyFile(input, cloud).ok());
  auto source = OpenPointFile(input);
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  RefineOptions options;
  options.factor = 2;
  auto summary = RunRefineJob(**source, PlySink(output), options);
  ASSERT_FALSE(summary.ok());
  EXPECT_EQ(summary.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(summary.status().message().find("point index 777: normal (0, 0, 2) has length 2"),
            std::string::npos)
      << summary.status().message();
  EXPECT_FALSE(std::filesystem::exists(output));
}

// A source that hides its input's point count, as a stream without a declared count does.
class UndeclaredCount : public PointSource {
 public:
  explicit UndeclaredCount(std::unique_ptr<PointSource> source) : source_(std::move(source)) {
    info_ = source_->info();
    info_.point_count.reset();
  }
  const CloudInfo& info() const override { return info_; }
  Result<PointBatch> Next() override { return source_->Next(); }

 private:
  std::unique_ptr<PointSource> source_;
  CloudInfo info_;
};

TEST(RefineJobOutputLimitTest, AnOutputBeyondTheLimitIsRefusedBeforeAnyIsWritten) {
  testing::ScratchDir dir;
  PointBatch cloud({.normals = true});
  for (int i = 0; i < 2'000; ++i)
    cloud.Append(Vec3f(float(i % 40), float(i / 40), 0), Vec3f(0, 0, 1));
  const std::string input = dir.File("flat.ply"), output = dir.File("out.ply");
  ASSERT_TRUE(WritePlyFile(input, cloud).ok());
  RefineOptions options;
  options.factor = 500;  // 1,000,000 points from 2,000
  EngineOptions engine;
  engine.max_output_points = 100'000;
  for (bool declared : {true, false}) {
    SCOPED_TRACE(declared ? "count declared" : "count not declared");
    auto file = OpenPointFile(input);
    ASSERT_TRUE(file.ok()) << file.status().ToString();
    std::unique_ptr<PointSource> source = std::move(*file);
    if (!declared) source = std::make_unique<UndeclaredCount>(std::move(source));
    auto summary = RunRefineJob(*source, PlySink(output), options, {}, engine);
    ASSERT_FALSE(summary.ok());
    EXPECT_EQ(summary.status().code(), StatusCode::kResourceExhausted);
    EXPECT_EQ(summary.status().message(),
              "the output of 1000000 points is beyond the limit of 100000 points a job "
              "(--max-output-points-per-job)");
    EXPECT_FALSE(std::filesystem::exists(output));
  }
  // Within the limit the same job runs.
  options.factor = 50;
  auto source = OpenPointFile(input);
  ASSERT_TRUE(source.ok());
  auto summary = RunRefineJob(**source, PlySink(output), options, {}, engine);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_EQ(summary->stats.output_points, 100'000u);
}

}  // namespace
}  // namespace pcm

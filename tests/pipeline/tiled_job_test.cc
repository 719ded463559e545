// RunSimplifyJob through the tiled engine: a memory limit (here a tile budget) small enough to cut
// the cloud into hundreds of tiles on disk gives the in-memory job's bytes, and whatever happens
// the job's directory goes with it.
#include <atomic>
#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "core/io/point_file.h"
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

class TiledJobTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::ScratchDir();
    input_ = dir_->File("bunny-1m.ply");
    const auto model = testing::SampleModel("bunny.off", 1'000'000, 7);
    ASSERT_TRUE(WritePlyFile(input_, model.samples.points).ok());
    // The in-memory job, once: what every tiled run must give.
    whole_ = dir_->File("whole.ply");
    auto summary = Run(whole_, EngineOptions{});
    ASSERT_TRUE(summary.ok()) << summary.status().ToString();
    ASSERT_EQ(summary->tiles, 1u);
  }
  static void TearDownTestSuite() { delete dir_; }

  static Result<SimplifyJobSummary> Run(const std::string& output, const EngineOptions& engine,
                                        const JobContext& context = {}) {
    return RunOn(input_, output, engine, context);
  }
  static Result<SimplifyJobSummary> RunOn(const std::string& input, const std::string& output,
                                          const EngineOptions& engine,
                                          const JobContext& context = {}) {
    auto source = OpenPointFile(input, ReadOptions{.read_normals = false});
    if (!source.ok()) return source.status();
    SinkFactory sink = [&](const OutputHeader& header) {
      return OpenPlyWriter(
          output,
          PlyWriteOptions{{.normals = true, .features = true}, header.comments, header.origin});
    };
    return RunSimplifyJob(**source, sink, SimplifyOptions{.rate = 0.1}, context, engine);
  }

  // Tiles of at most 4096 points (the least the engine allows): hundreds of them.
  static EngineOptions Tiled(const std::filesystem::path& work, TileStorage* storage = nullptr) {
    EngineOptions engine;
    engine.tile_budget = 4096;
    engine.work_dir = work;
    engine.storage = storage;
    return engine;
  }

  static testing::ScratchDir* dir_;
  static std::string input_;
  static std::string whole_;
};

testing::ScratchDir* TiledJobTest::dir_ = nullptr;
std::string TiledJobTest::input_;
std::string TiledJobTest::whole_;

TEST_F(TiledJobTest, HundredsOfTilesOnDiskGiveTheInMemoryBytes) {
  const std::filesystem::path work = dir_->File("work");
  std::filesystem::create_directories(work);
  for (int threads : {1, 2}) {
    const std::string output = dir_->File("tiled-" + std::to_string(threads) + ".ply");
    JobContext context;
    context.threads = threads;
    auto summary = Run(output, Tiled(work), context);
    ASSERT_TRUE(summary.ok()) << summary.status().ToString();
    std::printf("%d threads: %llu tiles, peak disk %.1f MB, first output after %.2f s\n", threads,
                static_cast<unsigned long long>(summary->tiles), summary->peak_disk_bytes / 1e6,
                summary->seconds_first_output);
    EXPECT_GE(summary->tiles, 100u);
    EXPECT_EQ(summary->stats.output_points, 100'000u);
    // At least the input's 12 bytes a point, spilled and in tiles at once.
    EXPECT_GE(summary->peak_disk_bytes, 2 * 12'000'000u);
    EXPECT_EQ(Slurp(output), Slurp(whole_)) << threads << " threads";
    EXPECT_EQ(EntriesIn(work), 0u) << "the job's directory is removed";
  }
}

TEST_F(TiledJobTest, AFullDiskEndsTheJobNamingTheFileAndLeavesNothing) {
  const std::filesystem::path work = dir_->File("work-full");
  std::filesystem::create_directories(work);
  // While spilling (the input is 12 MB), while distributing, and in the tiles' later passes.
  for (uint64_t capacity : {5'000'000ull, 20'000'000ull, 30'000'000ull}) {
    testing::FaultyStorage full(capacity);
    const std::string output = dir_->File("full.ply");
    auto summary = Run(output, Tiled(work, &full));
    testing::ExpectEndedCleanly(summary.status(), StatusCode::kResourceExhausted, work, output,
                                "capacity " + std::to_string(capacity));
  }
}

TEST_F(TiledJobTest, CancellingInAnyPassLeavesNothing) {
  const std::filesystem::path work = dir_->File("work-cancel");
  std::filesystem::create_directories(work);
  for (Phase phase : {Phase::kDistribute, Phase::kAnalyze, Phase::kSelect}) {
    std::atomic<bool> cancelled{false};
    JobContext context;
    context.cancelled = &cancelled;
    context.on_progress = [&](const Progress& p) {
      if (p.phase == phase) cancelled = true;
    };
    const std::string output = dir_->File("cancelled.ply");
    auto summary = Run(output, Tiled(work), context);
    testing::ExpectEndedCleanly(summary.status(), StatusCode::kCancelled, work, output,
                                PhaseName(phase));
  }
}

// Clouds that stress the tiling: identical points (one cell holds them all, a tile the plan cannot
// cut), a plane (zero extent on an axis), heavy duplication, a single point.
TEST_F(TiledJobTest, DegenerateCloudsGiveTheInMemoryBytesWhenTiled) {
  const std::filesystem::path work = dir_->File("work-degenerate");
  std::filesystem::create_directories(work);
  const auto bunny = testing::SampleModel("bunny.off", 30'000, 5).samples.points;
  std::map<std::string, PointBatch> clouds;
  PointBatch& equal = clouds["all equal"];
  for (int i = 0; i < 20'000; ++i) equal.Append(Vec3f(1.5f, -2, 3));
  PointBatch& plane = clouds["plane"];
  for (int i = 0; i < 50'000; ++i)
    plane.Append(Vec3f(float(i % 250) * 0.01f, float(i / 250) * 0.01f, 7));
  PointBatch& twice = clouds["duplicates"];
  for (int k = 0; k < 2; ++k) {
    for (const Vec3f& p : bunny.positions()) twice.Append(p);
  }
  clouds["one point"].Append(Vec3f(4, 5, 6));
  for (const auto& [name, cloud] : clouds) {
    const std::string input = dir_->File("degenerate.ply");
    ASSERT_TRUE(WritePlyFile(input, cloud).ok());
    const std::string whole = dir_->File("degenerate-whole.ply");
    const std::string tiled = dir_->File("degenerate-tiled.ply");
    auto in_memory = RunOn(input, whole, EngineOptions{});
    ASSERT_TRUE(in_memory.ok()) << name << ": " << in_memory.status().ToString();
    auto on_disk = RunOn(input, tiled, Tiled(work));
    ASSERT_TRUE(on_disk.ok()) << name << ": " << on_disk.status().ToString();
    std::printf("%s: %llu points in %llu tiles -> %llu\n", name.c_str(),
                static_cast<unsigned long long>(cloud.size()),
                static_cast<unsigned long long>(on_disk->tiles),
                static_cast<unsigned long long>(on_disk->stats.output_points));
    EXPECT_EQ(on_disk->stats.output_points, in_memory->stats.output_points) << name;
    EXPECT_GE(on_disk->stats.output_points, 1u) << name;
    EXPECT_EQ(Slurp(tiled), Slurp(whole)) << name;
    EXPECT_EQ(EntriesIn(work), 0u) << name;
  }
}

TEST_F(TiledJobTest, AMissingWorkDirectoryIsNamed) {
  auto summary = Run(dir_->File("x.ply"), Tiled("/nonexistent/pcm-work"));
  ASSERT_FALSE(summary.ok());
  EXPECT_NE(summary.status().message().find("/nonexistent/pcm-work"), std::string::npos)
      << summary.status().message();
}

}  // namespace
}  // namespace pcm

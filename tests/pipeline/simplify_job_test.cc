#include "core/pipeline/simplify_job.h"

#include <atomic>
#include <cstdio>

#include <gtest/gtest.h>

#include "core/geometry/box.h"
#include "core/geometry/kd_tree.h"
#include "core/io/origin.h"
#include "core/io/point_file.h"
#include "tests/support/models.h"
#include "tests/support/test_support.h"

namespace pcm {
namespace {

class SimplifyJobTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto model = testing::SampleModel("fandisk.off", 200'000, 3);
    input_ = dir_.File("fandisk-200k.ply");
    ASSERT_TRUE(WritePlyFile(input_, model.samples.points).ok());
  }

  Result<SimplifyJobSummary> Run(const std::string& output, const SimplifyOptions& options,
                                 const JobContext& context = {}) {
    auto source = OpenPointFile(input_, ReadOptions{.read_normals = false});
    if (!source.ok()) return source.status();
    SinkFactory sink = [&](const OutputHeader& header) {
      return OpenPlyWriter(
          output,
          PlyWriteOptions{{.normals = true, .features = true}, header.comments, header.origin});
    };
    return RunSimplifyJob(**source, sink, options, context);
  }

  testing::ScratchDir dir_;
  std::string input_;
};

TEST_F(SimplifyJobTest, FileToFileWritesTheCompactCloudWithItsHeader) {
  const std::string output = dir_.File("out.ply");
  auto summary = Run(output, SimplifyOptions{.rate = 0.05});
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_EQ(summary->stats.input_points, 200'000u);
  EXPECT_EQ(summary->stats.output_points, 10'000u);
  auto source = OpenPointFile(output);
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  const CloudInfo& info = (*source)->info();
  EXPECT_TRUE(info.attributes.normals);
  EXPECT_TRUE(info.attributes.features);
  EXPECT_EQ(info.point_count, 10'000u);
  for (const char* comment : {"pcm original_points 200000", "pcm rate 0.05"}) {
    EXPECT_NE(std::find(info.comments.begin(), info.comments.end(), comment), info.comments.end())
        << comment;
  }
  auto compact = ReadPointFile(output);
  ASSERT_TRUE(compact.ok());
  size_t tagged[3] = {0, 0, 0};
  for (Feature f : compact->features()) ++tagged[static_cast<int>(f)];
  EXPECT_EQ(tagged[0] + tagged[1] + tagged[2], 10'000u);
  EXPECT_GT(tagged[1], 100u) << "fandisk has many crease points";
}

TEST_F(SimplifyJobTest, OutputBytesDoNotDependOnThreads) {
  const std::string one = dir_.File("one.ply"), two = dir_.File("two.ply");
  ASSERT_TRUE(Run(one, {}, JobContext{.threads = 1}).ok());
  ASSERT_TRUE(Run(two, {}, JobContext{.threads = 2}).ok());
  EXPECT_EQ(testing::ReadFileBytes(one), testing::ReadFileBytes(two));
}

TEST_F(SimplifyJobTest, TruncatedInputFailsAndLeavesNoOutput) {
  const std::string bytes = testing::ReadFileBytes(input_);
  testing::WriteFile(input_, bytes.substr(0, bytes.size() / 2));
  const size_t before = dir_.EntryCount();
  auto summary = Run(dir_.File("out.ply"), {});
  ASSERT_FALSE(summary.ok());
  EXPECT_EQ(summary.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(summary.status().message().find("fandisk-200k.ply"), std::string::npos)
      << summary.status().message();
  EXPECT_EQ(dir_.EntryCount(), before);
}

TEST_F(SimplifyJobTest, CancelledJobStopsAndLeavesNoOutput) {
  std::atomic<bool> cancelled{true};
  const size_t before = dir_.EntryCount();
  auto summary = Run(dir_.File("out.ply"), {}, JobContext{.cancelled = &cancelled});
  EXPECT_EQ(summary.status().code(), StatusCode::kCancelled);
  EXPECT_EQ(dir_.EntryCount(), before);
}

TEST_F(SimplifyJobTest, BadOptionsAreRefusedBeforeReading) {
  SimplifyOptions bad;
  bad.octree.leaf_capacity = 0;
  auto summary = Run(dir_.File("out.ply"), bad);
  EXPECT_EQ(summary.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(summary.status().message().find("leaf capacity 0"), std::string::npos);
}

// Simplifies <dir>/<name>.ply into <dir>/<name>-out.ply and reads that back with its origin.
PointBatch SimplifyFile(const testing::ScratchDir& dir, const std::string& name, Vec3d& origin,
                        const EngineOptions& engine = {}) {
  auto source = OpenPointFile(dir.File(name + ".ply"));
  EXPECT_TRUE(source.ok()) << source.status().ToString();
  const std::string output = dir.File(name + "-out.ply");
  SinkFactory sink = [&](const OutputHeader& header) {
    return OpenPlyWriter(
        output,
        PlyWriteOptions{{.normals = true, .features = true}, header.comments, header.origin});
  };
  EXPECT_TRUE(RunSimplifyJob(**source, sink, SimplifyOptions{.rate = 0.1}, {}, engine).ok());
  auto read = ReadPointFile(output, {}, &origin);
  EXPECT_TRUE(read.ok()) << read.status().ToString();
  return read.ok() ? std::move(*read) : PointBatch();
}

// A model moved to georeferenced coordinates (x ≈ 500 000 m) gives the moved result of the
// model. When its first point rounds to zero, the reader takes the move itself as the origin,
// so the offsets, and so every choice, are the unmoved cloud's: the same points, normals and
// tags, up to the double rounding of the written coordinates (nanometres).
TEST(SimplifyJobGeoreferencedTest, MovedModelGivesTheMovedResult) {
  testing::ScratchDir dir;
  PointBatch bunny = testing::SampleModel("bunny.off", 100'000, 9).samples.points.Clone();
  const Vec3f first = bunny.positions()[0];
  for (Vec3f& p : bunny.positions()) p -= first;  // the first point at 0
  const Vec3d shift(500'000, 4'500'000, 100);
  ASSERT_TRUE(WritePlyFile(dir.File("here.ply"), bunny).ok());
  ASSERT_TRUE(WritePlyFile(dir.File("there.ply"), bunny, {}, shift).ok());
  Vec3d here_origin, there_origin;
  const PointBatch here = SimplifyFile(dir, "here", here_origin);
  const PointBatch there = SimplifyFile(dir, "there", there_origin);
  EXPECT_EQ(here_origin, Vec3d::Zero());
  EXPECT_EQ(there_origin, shift);
  ASSERT_EQ(here.size(), there.size());
  ASSERT_EQ(here.size(), 10'000u);
  for (size_t i = 0; i < here.size(); ++i) {
    // The file holds origin + offset as doubles: offsets near 0 keep bits down to 2^-30 there.
    ASSERT_LT((here.positions()[i] - there.positions()[i]).cwiseAbs().maxCoeff(), 1e-8f) << i;
    ASSERT_EQ(here.normals()[i], there.normals()[i]) << "point " << i;
    ASSERT_EQ(here.features()[i], there.features()[i]) << "point " << i;
  }
  // Through tiles on disk (the origin travels with the tile set): the same doubles.
  EngineOptions tiled;
  tiled.tile_budget = 4096;
  tiled.work_dir = dir.path();
  Vec3d tiled_origin;
  const PointBatch there_tiled = SimplifyFile(dir, "there", tiled_origin, tiled);
  EXPECT_EQ(tiled_origin, shift);
  ASSERT_EQ(there_tiled.size(), there.size());
  for (size_t i = 0; i < there.size(); ++i) {
    ASSERT_EQ(there_tiled.positions()[i], there.positions()[i]) << i;
    ASSERT_EQ(there_tiled.normals()[i], there.normals()[i]) << i;
  }
}

// In general the origin is the first point rounded, so the offsets differ from the unmoved
// ones by whole units and float rounding: the result is the moved one within that rounding.
TEST(SimplifyJobGeoreferencedTest, AnyMoveGivesTheMovedResultWithinFloatPrecision) {
  testing::ScratchDir dir;
  const PointBatch bunny = testing::SampleModel("bunny.off", 100'000, 9).samples.points.Clone();
  const Vec3d shift(500'000.37, 4'500'000.81, 100.5);
  ASSERT_TRUE(WritePlyFile(dir.File("here.ply"), bunny).ok());
  ASSERT_TRUE(WritePlyFile(dir.File("there.ply"), bunny, {}, shift).ok());
  Vec3d here_origin, there_origin;
  const PointBatch here = SimplifyFile(dir, "here", here_origin);
  PointBatch there = SimplifyFile(dir, "there", there_origin);
  ASSERT_EQ(here.size(), there.size());
  Rebase(there.positions(), there_origin, shift);  // offsets from the move: comparable to here
  const PointKdTree tree(here.positions());
  const double diagonal = BoundingBox(here.positions()).Diagonal();
  size_t close = 0;
  for (const Vec3f& p : there.positions()) close += tree.Nearest(p).distance < 1e-6 * diagonal;
  std::printf("%zu of %zu moved points within 1e-6 diagonals of an unmoved one\n", close,
              there.size());
  EXPECT_GE(close, there.size() * 99 / 100);
}

}  // namespace
}  // namespace pcm

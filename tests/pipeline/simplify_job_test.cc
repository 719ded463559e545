#include "core/pipeline/simplify_job.h"

#include <atomic>

#include <gtest/gtest.h>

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
    SinkFactory sink = [&](const std::vector<std::string>& comments) {
      return OpenPlyWriter(output, PlyWriteOptions{{.normals = true, .features = true}, comments});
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

}  // namespace
}  // namespace pcm

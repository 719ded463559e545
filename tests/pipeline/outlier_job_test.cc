// Gross outliers through whole jobs: a few points thousands to billions of sizes away from a cloud
// are set aside and counted, and every byte of the output is what the cloud gives without them,
// in memory and in tiles; a point merely far (a few sizes) stays in.
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/io/point_file.h"
#include "core/pipeline/refine_job.h"
#include "core/pipeline/simplify_job.h"
#include "tests/pipeline/job_files.h"
#include "tests/support/models.h"
#include "tests/support/test_support.h"

namespace pcm {
namespace {

using testing::PlySink;

std::string Slurp(const std::string& path) { return testing::ReadFileBytes(path); }

// `cloud` with `extra` points spliced in after its first third (not at an end, where a reader's
// first point fixes the origin), each with the normal +z and the tag flat when the cloud has them.
PointBatch WithPoints(const PointBatch& cloud, const std::vector<Vec3f>& extra) {
  PointBatch out(cloud.attributes());
  const size_t at = cloud.size() / 3;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (i == at) {
      for (const Vec3f& p : extra) {
        if (!cloud.has_normals()) {
          out.Append(p);
        } else if (!cloud.has_features()) {
          out.Append(p, Vec3f::UnitZ());
        } else {
          out.Append(p, Vec3f::UnitZ(), Feature::kFlat);
        }
      }
    }
    out.AppendFrom(cloud, i);
  }
  return out;
}

class OutlierJobTest : public ::testing::Test {
 protected:
  std::string Write(const PointBatch& cloud, const std::string& name) {
    const std::string path = dir_.File(name);
    EXPECT_TRUE(WritePlyFile(path, cloud).ok());
    return path;
  }

  // Tiles of at most 4096 points (the least the engine allows), or one in memory.
  EngineOptions Engine(bool tiled) {
    EngineOptions engine;
    if (tiled) {
      engine.tile_budget = 4096;
      engine.work_dir = dir_.path();
    }
    return engine;
  }

  Result<SimplifyJobSummary> Simplify(const std::string& input, const std::string& output,
                                      bool tiled) {
    auto source = OpenPointFile(input, ReadOptions{.read_normals = false});
    if (!source.ok()) return source.status();
    return RunSimplifyJob(**source, PlySink(output), SimplifyOptions{.rate = 0.1}, {},
                          Engine(tiled));
  }

  Result<RefineJobSummary> Refine(const std::string& input, const std::string& output, bool tiled) {
    auto source = OpenPointFile(input, ReadOptions{});
    if (!source.ok()) return source.status();
    RefineOptions options;
    options.rate = 1.0;
    return RunRefineJob(**source, PlySink(output), options, {}, Engine(tiled));
  }

  testing::ScratchDir dir_;
};

// The case: a 200,000-point fandisk gave 27,215 leaves alone, 1,127 with one point 10^5
// away, 11 at 10^6 and 2 at 10^9.
TEST_F(OutlierJobTest, SimplifyGivesTheCleanCloudsBytesWithFarPointsAdded) {
  const PointBatch fandisk = testing::SampleModel("fandisk.off", 200'000, 7).samples.points;
  const std::string clean = dir_.File("clean.ply");
  auto reference = Simplify(Write(fandisk, "fandisk.ply"), clean, false);
  ASSERT_TRUE(reference.ok()) << reference.status().ToString();
  ASSERT_EQ(reference->outliers, 0u);
  const std::vector<std::vector<Vec3f>> cases = {
      {Vec3f(1e5f, 0, 0)},
      {Vec3f(0, 1e6f, 0)},
      {Vec3f(0, 0, -1e9f), Vec3f(3e9f, 2e9f, 1e9f), Vec3f(-40, 0, 0)},
  };
  for (const std::vector<Vec3f>& extra : cases) {
    const std::string input = Write(WithPoints(fandisk, extra), "with-outliers.ply");
    for (bool tiled : {false, true}) {
      const std::string what = std::to_string(extra.size()) + " outliers, first at " +
                               std::to_string(extra[0].norm()) + (tiled ? ", tiled" : "");
      const std::string output = dir_.File("out.ply");
      auto summary = Simplify(input, output, tiled);
      ASSERT_TRUE(summary.ok()) << what << ": " << summary.status().ToString();
      std::printf("%s: %llu set aside, %llu leaves, %llu tiles\n", what.c_str(),
                  static_cast<unsigned long long>(summary->outliers),
                  static_cast<unsigned long long>(summary->stats.leaves),
                  static_cast<unsigned long long>(summary->tiles));
      EXPECT_EQ(summary->outliers, extra.size()) << what;
      EXPECT_EQ(summary->stats.input_points, fandisk.size()) << what;
      EXPECT_GT(summary->tiles, tiled ? 10u : 0u) << what;
      EXPECT_EQ(summary->stats.leaves, reference->stats.leaves) << what;
      EXPECT_TRUE(Slurp(output) == Slurp(clean)) << what;
    }
  }
}

// Points a few of the cloud's sizes away are data (a tower beside a roof, a bird over a field):
// kept, and simplified with the rest.
TEST_F(OutlierJobTest, PointsAFewSizesAwayAreKept) {
  const PointBatch fandisk = testing::SampleModel("fandisk.off", 20'000, 7).samples.points;
  const std::string input = Write(WithPoints(fandisk, {Vec3f(5, 0, 0), Vec3f(0, -8, 0)}), "f.ply");
  auto summary = Simplify(input, dir_.File("out.ply"), false);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_EQ(summary->outliers, 0u);
  EXPECT_EQ(summary->stats.input_points, fandisk.size() + 2);
}

// Refinement reads a compact cloud, which can carry an outlier as well (written by another tool,
// or edited): set aside the same way, and the dense cloud is the clean one's.
TEST_F(OutlierJobTest, RefineGivesTheCleanCloudsBytesWithAFarPointAdded) {
  const PointBatch fandisk = testing::SampleModel("fandisk.off", 100'000, 7).samples.points;
  const std::string compact = dir_.File("compact.ply");
  ASSERT_TRUE(Simplify(Write(fandisk, "fandisk.ply"), compact, false).ok());
  auto compact_cloud = ReadPointFile(compact);
  ASSERT_TRUE(compact_cloud.ok()) << compact_cloud.status().ToString();
  const std::string clean = dir_.File("clean.ply");
  auto reference = Refine(compact, clean, false);
  ASSERT_TRUE(reference.ok()) << reference.status().ToString();
  ASSERT_EQ(reference->stats.output_points, fandisk.size());

  const std::string input = dir_.File("with-outlier.ply");
  ASSERT_TRUE(WritePlyFile(input, WithPoints(*compact_cloud, {Vec3f(0, 1e6f, 0)}),
                           {"pcm original_points 100000"})
                  .ok());
  for (bool tiled : {false, true}) {
    const std::string output = dir_.File("out.ply");
    auto summary = Refine(input, output, tiled);
    ASSERT_TRUE(summary.ok()) << summary.status().ToString();
    EXPECT_EQ(summary->outliers, 1u) << tiled;
    EXPECT_EQ(summary->stats.input_points, compact_cloud->size()) << tiled;
    EXPECT_TRUE(Slurp(output) == Slurp(clean)) << (tiled ? "tiled" : "in memory");
  }
}

}  // namespace
}  // namespace pcm

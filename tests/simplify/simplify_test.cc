#include "core/simplify/simplify.h"

#include <atomic>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include "core/geometry/kd_tree.h"
#include "core/simplify/tile_analysis.h"
#include "tests/support/models.h"

namespace pcm {
namespace {

PointBatch Positions(const PointBatch& cloud) {
  PointBatch out;
  out.AppendAll(cloud);
  return out;
}

class SimplifyModelTest : public ::testing::TestWithParam<const char*> {
 protected:
  static testing::SampledModel& Model(const std::string& name) {
    static std::map<std::string, testing::SampledModel> models;
    auto it = models.find(name);
    if (it == models.end()) {
      it = models.emplace(name, testing::SampleModel(name, 1'000'000, 7)).first;
    }
    return it->second;
  }
};

TEST_P(SimplifyModelTest, RateSweepLandsWithinOnePoint) {
  const auto& model = Model(GetParam());
  for (double rate : {0.01, 0.02, 0.05, 0.10, 0.20, 0.40, 0.60, 0.80, 0.95}) {
    SimplifyOptions options;
    options.rate = rate;
    auto result = Simplify(Positions(model.samples.points), options);
    ASSERT_TRUE(result.ok()) << result.status().ToString();
    const SimplifyStats& s = result->stats;
    std::printf(
        "%s rate %.2f: achieved %.4f, %lu points, leaves %lu (flat %lu crease %lu corner "
        "%lu special %lu)\n",
        GetParam(), rate, s.achieved_rate, s.output_points, s.leaves, s.leaves_by_class[0],
        s.leaves_by_class[1], s.leaves_by_class[2], s.leaves_by_class[3]);
    EXPECT_NEAR(s.achieved_rate, rate, 0.01) << GetParam();
    EXPECT_TRUE(s.target_reached);
    EXPECT_EQ(result->points.size(), s.output_points);
  }
}

TEST_P(SimplifyModelTest, SameBytesForAnyThreadCount) {
  const auto& model = Model(GetParam());
  auto run = [&](int threads) {
    tbb::task_arena arena(threads);
    return arena.execute([&] { return Simplify(Positions(model.samples.points), {}); });
  };
  auto one = run(1), two = run(2);
  ASSERT_TRUE(one.ok() && two.ok());
  ASSERT_EQ(one->points.size(), two->points.size());
  for (size_t i = 0; i < one->points.size(); ++i) {
    ASSERT_EQ(one->points.positions()[i], two->points.positions()[i]) << i;
    ASSERT_EQ(one->points.normals()[i], two->points.normals()[i]) << i;
    ASSERT_EQ(one->points.features()[i], two->points.features()[i]) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(BundledModels, SimplifyModelTest,
                         ::testing::Values("bunny.off", "fandisk.off"));

TEST(SimplifyTest, BunnyNormalsPointOutward) {
  const auto model = testing::SampleModel("bunny.off", 1'000'000, 7);
  auto result = Simplify(Positions(model.samples.points), {});
  ASSERT_TRUE(result.ok());
  // The nearest dense sample stands for the nearest mesh face; its normal is the face's.
  const PointKdTree dense(model.samples.points.positions());
  size_t agree = 0, unit = 0;
  const auto& out = result->points;
  for (size_t i = 0; i < out.size(); ++i) {
    const Neighbour n = dense.Nearest(out.positions()[i]);
    agree += out.normals()[i].dot(model.samples.points.normals()[n.index]) > 0;
    unit += std::abs(out.normals()[i].norm() - 1) < 1e-4f;
  }
  const double share = double(agree) / out.size();
  std::printf("bunny 1M at 10 %%: %.3f %% of %zu normals agree with the mesh\n", 100 * share,
              out.size());
  EXPECT_GE(share, 0.99);
  EXPECT_EQ(unit, out.size());
}

TEST(SimplifyTest, DegenerateCloudsFinish) {
  PointBatch same;
  for (int i = 0; i < 1000; ++i) same.Append(Vec3f(1, 2, 3));
  auto identical = Simplify(std::move(same), {});
  ASSERT_TRUE(identical.ok()) << identical.status().ToString();
  EXPECT_EQ(identical->stats.output_points, 100u);

  PointBatch single;
  single.Append(Vec3f(0, 0, 0));
  auto one = Simplify(std::move(single), {});
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->stats.output_points, 1u);
  EXPECT_FALSE(one->stats.target_reached);  // 10 % of 1 point rounds to 0
  EXPECT_NE(one->stats.shortfall.find("rounds to 0"), std::string::npos);
}

TEST(SimplifyTest, BadInputIsRefusedWithTheReason) {
  auto empty = Simplify(PointBatch{}, {});
  EXPECT_EQ(empty.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(empty.status().message().find("no points"), std::string::npos);

  PointBatch cloud;
  cloud.Append(Vec3f(0, 0, 0));
  SimplifyOptions bad;
  bad.rate = 1.5;
  auto rate = Simplify(std::move(cloud), bad);
  EXPECT_EQ(rate.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(rate.status().message().find("rate 1.5"), std::string::npos);

  PointBatch small;
  for (int i = 0; i < 10; ++i) small.Append(Vec3f(i, 0, 0));
  SimplifyOptions too_many;
  too_many.target_points = 50;
  auto over = Simplify(std::move(small), too_many);
  ASSERT_TRUE(over.ok());
  EXPECT_FALSE(over->stats.target_reached);
  EXPECT_EQ(over->stats.output_points, 10u);
}

// One tile may be a whole cloud of millions of points, whose analysis takes seconds: a cancel is
// seen inside it, not only once it is done.
TEST(SimplifyCancelTest, ATilesAnalysisStopsWhenTheJobIsCancelled) {
  PointBatch cloud = testing::SampleModel("fandisk.off", 50'000, 7).samples.points.Clone();
  const Octree tree = Octree::Build(cloud, OctreeOptions{});
  const simplify_internal::TileView view{cloud, tree, 0,
                                         static_cast<uint32_t>(tree.leaves().size()), NodeKey()};
  std::atomic<bool> cancelled{false};
  JobContext context;
  context.cancelled = &cancelled;
  const auto analysed = simplify_internal::AnalyzeTile(view, SimplifyOptions{}, context);
  ASSERT_TRUE(analysed.ok()) << analysed.status().ToString();
  EXPECT_EQ(analysed->leaves.summaries.size(), tree.leaves().size());
  cancelled = true;
  const auto stopped = simplify_internal::AnalyzeTile(view, SimplifyOptions{}, context);
  EXPECT_EQ(stopped.status().code(), StatusCode::kCancelled);
  EXPECT_NE(stopped.status().message().find("classifying leaves"), std::string::npos)
      << stopped.status().message();
}

}  // namespace
}  // namespace pcm

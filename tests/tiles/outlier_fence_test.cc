// The fence around a cloud's bulk: where it stands against the cloud's own box (measured on the
// sampled fandisk, not taken from the code), what it leaves out, and that the points' order, a
// far cluster of real size and georeferenced magnitudes do not fool it.
#include "core/tiles/outlier_fence.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

#include "core/geometry/box.h"
#include "tests/support/models.h"

namespace pcm {
namespace {

constexpr uint64_t kSeed = 13;

CoordinateHistogram HistogramOf(const PointBatch& cloud) {
  CoordinateHistogram histogram;
  histogram.Add(cloud.positions());
  return histogram;
}

size_t Outside(const Fence& fence, const PointBatch& cloud) {
  return std::count_if(cloud.positions().begin(), cloud.positions().end(),
                       [&](const Vec3f& p) { return !fence.Contains(p); });
}

TEST(OutlierFenceTest, StandsAboutSixteenSizesBeyondASampledSurface) {
  const PointBatch cloud = testing::SampleModel("fandisk.off", 100'000, kSeed).samples.points;
  const Box3f box = BoundingBox(cloud.positions());
  const double size = box.Extent().maxCoeff();
  const std::optional<Fence> fence = HistogramOf(cloud).FenceOfBulk();
  ASSERT_TRUE(fence.has_value());
  EXPECT_EQ(Outside(*fence, cloud), 0u);
  for (int axis = 0; axis < 3; ++axis) {
    // The bulk leaves out a thousandth of the points on each side, which on a surface sample is
    // a sliver of the box; bins round outward by at most 1/128 of a coordinate (0.004 here).
    const double below = (box.min[axis] - fence->min[axis]) / size;
    const double above = (fence->max[axis] - box.max[axis]) / size;
    EXPECT_GT(below, 15.5) << "axis " << axis;
    EXPECT_LT(below, 16.1) << "axis " << axis;
    EXPECT_GT(above, 15.5) << "axis " << axis;
    EXPECT_LT(above, 16.1) << "axis " << axis;
  }
  const Vec3f centre = 0.5f * (box.min + box.max);
  EXPECT_TRUE(fence->Contains(Vec3f(box.max.x() + 15 * size, centre.y(), centre.z())));
  EXPECT_FALSE(fence->Contains(Vec3f(box.max.x() + 17 * size, centre.y(), centre.z())));
  EXPECT_FALSE(fence->Contains(Vec3f(centre.x(), box.min.y() - 17 * size, centre.z())));
}

TEST(OutlierFenceTest, DoesNotDependOnThePointsOrder) {
  const PointBatch cloud = testing::SampleModel("bunny.off", 50'000, kSeed).samples.points;
  std::vector<size_t> order(cloud.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937_64(kSeed));
  PointBatch shuffled;
  for (size_t i : order) shuffled.Append(cloud.positions()[i]);
  const std::optional<Fence> a = HistogramOf(cloud).FenceOfBulk();
  CoordinateHistogram in_pieces;  // and fed in chunks
  for (size_t first = 0; first < shuffled.size(); first += 777) {
    in_pieces.Add(
        shuffled.positions().subspan(first, std::min<size_t>(777, shuffled.size() - first)));
  }
  const std::optional<Fence> b = in_pieces.FenceOfBulk();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->min, b->min);
  EXPECT_EQ(a->max, b->max);
}

// More than a thousandth of the points far away is a second object, not an outlier.
TEST(OutlierFenceTest, AFarClusterOfRealSizeIsPartOfTheBulk) {
  PointBatch cloud = testing::SampleModel("fandisk.off", 20'000, kSeed).samples.points;
  const PointBatch far = testing::SampleModel("bunny.off", 100, kSeed).samples.points;
  for (const Vec3f& p : far.positions()) cloud.Append(p + Vec3f(1e6f, 0, 0));  // 0.5 %
  const std::optional<Fence> fence = HistogramOf(cloud).FenceOfBulk();
  ASSERT_TRUE(fence.has_value());
  EXPECT_EQ(Outside(*fence, cloud), 0u);
}

// Coordinates in the millions (metres of a projected system, held as floats): bins are coarse
// there (1/128 of 5e6), but a point a billion units away is still far outside.
TEST(OutlierFenceTest, GeoreferencedMagnitudesStillFenceAGrossOutlier) {
  PointBatch cloud;
  std::mt19937_64 random(kSeed);
  std::uniform_real_distribution<float> metres(0, 1000);
  for (int i = 0; i < 10'000; ++i) {
    cloud.Append(Vec3f(5e5f + metres(random), 4.5e6f + metres(random), 100 + metres(random) / 20));
  }
  cloud.Append(Vec3f(5e5f, 4.5e6f, 1e9f));
  const std::optional<Fence> fence = HistogramOf(cloud).FenceOfBulk();
  ASSERT_TRUE(fence.has_value());
  EXPECT_EQ(Outside(*fence, cloud), 1u);
  EXPECT_FALSE(fence->Contains(cloud.positions().back()));
}

TEST(OutlierFenceTest, AThousandPointsOrMoreHaveAFence) {
  PointBatch line;
  for (int i = 0; i < 998; ++i) line.Append(Vec3f(float(i), 0, 0));
  line.Append(Vec3f(1e9f, 0, 0));
  EXPECT_FALSE(HistogramOf(line).FenceOfBulk().has_value());
  EXPECT_FALSE(CoordinateHistogram().FenceOfBulk().has_value());
  line.Append(Vec3f(998, 0, 0));
  const std::optional<Fence> fence = HistogramOf(line).FenceOfBulk();
  ASSERT_TRUE(fence.has_value());
  EXPECT_EQ(Outside(*fence, line), 1u);
  EXPECT_FALSE(fence->Contains(Vec3f(1e9f, 0, 0)));
}

TEST(OutlierFenceTest, RemoveOutsideKeepsTheOthersInOrderWithTheirPlanes) {
  PointBatch points(Attributes{.normals = true, .features = true});
  for (int i = 0; i < 10; ++i) {
    const float x = i % 3 == 1 ? 1e9f : float(i);
    points.Append(Vec3f(x, 0, 0), Vec3f(0, 0, float(i)), static_cast<Feature>(i % 3));
  }
  const Fence fence{Vec3d::Constant(-100), Vec3d::Constant(100)};
  EXPECT_EQ(RemoveOutside(fence, points), 3u);
  ASSERT_EQ(points.size(), 7u);
  const std::vector<int> kept = {0, 2, 3, 5, 6, 8, 9};
  for (size_t k = 0; k < kept.size(); ++k) {
    EXPECT_EQ(points.positions()[k].x(), float(kept[k]));
    EXPECT_EQ(points.normals()[k].z(), float(kept[k]));
    EXPECT_EQ(points.features()[k], static_cast<Feature>(kept[k] % 3));
  }
}

}  // namespace
}  // namespace pcm

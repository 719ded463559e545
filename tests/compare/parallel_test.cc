// core/compare/parallel.h: the query order that makes the parallel loops cache-friendly.
#include "core/compare/parallel.h"

#include <algorithm>
#include <numeric>

#include <gtest/gtest.h>

#include "tests/compare/brute_force.h"

namespace pcm {
namespace {

TEST(SpatialOrderTest, IsAPermutationInMortonOrder) {
  const auto points = testing::RandomPoints(5000, 101);
  const std::vector<uint32_t> order = compare_internal::SpatialOrder(points);
  std::vector<uint32_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  std::vector<uint32_t> identity(points.size());
  std::iota(identity.begin(), identity.end(), 0u);
  EXPECT_EQ(sorted, identity);
  // Consecutive points are near one another: several times closer on average than in the input
  // order.
  double step_ordered = 0, step_input = 0;
  for (size_t i = 1; i < points.size(); ++i) {
    step_ordered += (points[order[i]] - points[order[i - 1]]).norm();
    step_input += (points[i] - points[i - 1]).norm();
  }
  EXPECT_LT(step_ordered, step_input / 5);
  EXPECT_EQ(order, compare_internal::SpatialOrder(points));
  EXPECT_TRUE(compare_internal::SpatialOrder({}).empty());
  const std::vector<Vec3f> same(7, Vec3f(1, 2, 3));  // zero extent: ties keep index order
  const auto tied = compare_internal::SpatialOrder(same);
  EXPECT_TRUE(std::is_sorted(tied.begin(), tied.end()));
}

TEST(ForEachIndexTest, VisitsEveryIndexOnce) {
  std::vector<int> hits(10'000, 0);
  compare_internal::ForEachIndex(hits.size(), 64, [&](size_t i) { ++hits[i]; });
  EXPECT_EQ(std::count(hits.begin(), hits.end(), 1), static_cast<long>(hits.size()));
}

}  // namespace
}  // namespace pcm

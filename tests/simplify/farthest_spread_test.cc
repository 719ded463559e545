#include "core/simplify/farthest_spread.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <vector>

namespace pcm::simplify_internal {
namespace {

// Spreads `kept` of `points` from `first`, counting the positions asked for.
struct Spread {
  std::vector<size_t> picked;
  size_t lookups = 0;
};
Spread SpreadOf(const std::vector<Vec3f>& points, size_t first, uint32_t kept) {
  Spread spread;
  std::vector<float> distance;
  FarthestPointSpread(
      points.size(),
      [&](size_t j) -> const Vec3f& {
        ++spread.lookups;
        return points[j];
      },
      first, kept, distance, spread.picked);
  return spread;
}

TEST(FarthestPointSpreadTest, DuplicatePointsAreTakenInPointOrderInLinearTime) {
  // 20,000 copies of one point keeping 2,000: measuring every pick would ask for 40 M positions.
  const std::vector<Vec3f> same(20'000, Vec3f(0.5f, 0.25f, 0.125f));
  const Spread spread = SpreadOf(same, /*first=*/0, /*kept=*/2'000);
  ASSERT_EQ(spread.picked.size(), 1'999u);
  for (size_t k = 0; k < spread.picked.size(); ++k) EXPECT_EQ(spread.picked[k], k + 1);
  EXPECT_LE(spread.lookups, 2 * same.size());
}

TEST(FarthestPointSpreadTest, NeverPicksTheFirstPointOrOneTwice) {
  // Three distinct places, copies of each; the first kept point is in the middle of the list.
  std::vector<Vec3f> points;
  for (int copy = 0; copy < 5; ++copy) {
    for (float x : {0.0f, 1.0f, 2.0f}) points.push_back(Vec3f(x, 0, 0));
  }
  const size_t first = 7;  // x = 1
  const Spread spread = SpreadOf(points, first, static_cast<uint32_t>(points.size()));
  ASSERT_EQ(spread.picked.size(), points.size() - 1);
  const std::set<size_t> distinct(spread.picked.begin(), spread.picked.end());
  EXPECT_EQ(distinct.size(), spread.picked.size());
  EXPECT_EQ(distinct.count(first), 0u);
  // The two other places come first (x = 0 before x = 2 is a tie broken by position), then the
  // copies in point order.
  EXPECT_EQ(points[spread.picked[0]].x(), 0.0f);
  EXPECT_EQ(points[spread.picked[1]].x(), 2.0f);
  EXPECT_TRUE(std::is_sorted(spread.picked.begin() + 2, spread.picked.end()));
}

TEST(FarthestPointSpreadTest, DistinctPointsGoFarthestFirst) {
  // Ground truth by brute force: each pick is a point whose distance to the picked set is the
  // largest left.
  std::mt19937 random(7);
  std::uniform_real_distribution<float> unit(0, 1);
  std::vector<Vec3f> points(300);
  for (Vec3f& p : points) p = Vec3f(unit(random), unit(random), unit(random));
  const Spread spread = SpreadOf(points, 42, 40);
  ASSERT_EQ(spread.picked.size(), 39u);
  std::vector<size_t> chosen = {42};
  for (size_t pick : spread.picked) {
    auto gap = [&](size_t j) {
      float d = std::numeric_limits<float>::infinity();
      for (size_t c : chosen) d = std::min(d, (points[j] - points[c]).squaredNorm());
      return d;
    };
    float farthest = 0;
    for (size_t j = 0; j < points.size(); ++j) farthest = std::max(farthest, gap(j));
    EXPECT_EQ(gap(pick), farthest);
    chosen.push_back(pick);
  }
}

}  // namespace
}  // namespace pcm::simplify_internal

#include "core/compare/compact_bias.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "core/simplify/simplify.h"
#include "tests/compare/brute_force.h"
#include "tests/support/models.h"

namespace pcm {
namespace {

using testing::BruteForceNearest;
using testing::RandomPoints;

CompactReport CompareAt(std::span<const Vec3f> original, const PointBatch& compact) {
  const PointKdTree original_tree(original);
  const PointKdTree compact_tree(compact.positions());
  return CompareCompact(original_tree, original, compact,
                        MatchNearest(compact_tree, compact.positions(), original));
}

// ξ̄ of §6.1.3 by brute force: sort all original points by distance to p′.
double BruteForceXi(const Vec3f& p, std::span<const Vec3f> original, size_t k) {
  std::vector<std::pair<double, size_t>> by_distance;
  for (size_t j = 0; j < original.size(); ++j) {
    by_distance.push_back({(original[j] - p).cast<double>().norm(), j});
  }
  std::partial_sort(by_distance.begin(), by_distance.begin() + k, by_distance.end());
  Vec3d mean = Vec3d::Zero();
  double sum = 0;
  for (size_t i = 0; i < k; ++i) {
    mean += original[by_distance[i].second].cast<double>();
    sum += by_distance[i].first;
  }
  mean /= static_cast<double>(k);
  double radius = 0;
  for (size_t i = 0; i < k; ++i) {
    radius = std::max(radius, (original[by_distance[i].second].cast<double>() - mean).norm());
  }
  return sum / (k * radius);
}

TEST(CompactBiasTest, EqualsBruteForceOverallAndByFeature) {
  const auto original = RandomPoints(3000, 61);
  // Every 7th original point, and some points off the original, with cycling tags.
  PointBatch compact(Attributes{.normals = true, .features = true});
  const auto jitter = RandomPoints(original.size(), 62, 0.02f);
  for (size_t i = 0; i < original.size(); i += 7) {
    compact.Append(original[i] + (i % 2 ? jitter[i] : Vec3f::Zero()), Vec3f::UnitZ(),
                   static_cast<Feature>(i % 3));
  }
  const CompactReport r = CompareAt(original, compact);
  const size_t m = original.size(), n = compact.size();
  EXPECT_EQ(r.original_points, m);
  EXPECT_EQ(r.compact_points, n);
  EXPECT_DOUBLE_EQ(r.capacity, static_cast<double>(m) / n);
  EXPECT_EQ(r.cluster_size, static_cast<uint32_t>(std::ceil(static_cast<double>(m) / n)));
  EXPECT_NEAR(r.overall.capacity, r.capacity, 1e-12);  // every original point has one nearest

  std::array<double, kFeatureCount> xi_sum{}, cells{};
  std::array<size_t, kFeatureCount> count{};
  for (const Vec3f& p : original) {
    const auto nn = BruteForceNearest(p, compact.positions());
    cells[static_cast<int>(compact.features()[nn.index])] += 1;
  }
  double all = 0;
  for (size_t i = 0; i < n; ++i) {
    const double xi = BruteForceXi(compact.positions()[i], original, r.cluster_size);
    const int f = static_cast<int>(compact.features()[i]);
    xi_sum[f] += xi;
    ++count[f];
    all += xi;
  }
  EXPECT_NEAR(r.overall.delta, all / n, 1e-9);
  ASSERT_TRUE(r.has_features);
  for (int f = 0; f < kFeatureCount; ++f) {
    EXPECT_EQ(r.by_feature[f].points, count[f]);
    EXPECT_NEAR(r.by_feature[f].delta, xi_sum[f] / count[f], 1e-9) << f;
    EXPECT_NEAR(r.by_feature[f].capacity, cells[f] / count[f], 1e-9) << f;
    EXPECT_EQ(r.by_feature[f].degenerate, 0u);
  }
  std::printf("random: num %.3f, k %u, delta %.4f\n", r.capacity, r.cluster_size, r.overall.delta);
}

TEST(CompactBiasTest, DuplicateClustersAreCountedNotAveraged) {
  // Three copies of each point: with ⌈num⌉ = 3 every cluster is one point three times.
  std::vector<Vec3f> original;
  PointBatch compact;
  for (const Vec3f& p : RandomPoints(100, 63)) {
    original.insert(original.end(), {p, p, p});
    compact.Append(p);
  }
  compact.Append(original[0]);  // n = 101: ⌈300 / 101⌉ = 3
  const CompactReport r = CompareAt(original, compact);
  EXPECT_EQ(r.cluster_size, 3u);
  EXPECT_EQ(r.overall.degenerate, compact.size());
  EXPECT_EQ(r.overall.delta, 0);
  EXPECT_FALSE(r.has_features);
}

// The bunny, sampled and simplified by the project's own simplifier at two rates.
TEST(CompactBiasTest, SimplifiedBunnyHasAPlausibleDelta) {
  const auto model = testing::SampleModel("bunny.off", 200'000, 7);
  const auto original = model.samples.points.positions();
  for (double rate : {0.4, 0.1}) {
    SimplifyOptions options;
    options.rate = rate;
    PointBatch dense;
    for (const Vec3f& p : original) dense.Append(p);
    auto simplified = Simplify(std::move(dense), options);
    ASSERT_TRUE(simplified.ok()) << simplified.status().ToString();
    const CompactReport r = CompareAt(original, simplified->points);
    std::printf(
        "bunny 200k at %.0f %%: num %.2f (k %u), capacity flat %.2f crease %.2f corner %.2f, "
        "delta %.4f (flat %.4f, crease %.4f, corner %.4f; points %lu/%lu/%lu)\n",
        100 * r.rate, r.capacity, r.cluster_size, r.by_feature[0].capacity,
        r.by_feature[1].capacity, r.by_feature[2].capacity, r.overall.delta, r.by_feature[0].delta,
        r.by_feature[1].delta, r.by_feature[2].delta, r.by_feature[0].points,
        r.by_feature[1].points, r.by_feature[2].points);
    EXPECT_NEAR(r.rate, rate, 0.01);
    // Measured (see the printed line): δ is the mean distance from p′ to its ⌈num⌉ nearest
    // originals over their radius around their mean; for p′ at the centre of a uniform disc
    // that is 2/3 whatever the rate, so δ stays near 0.6–0.7 and does not reproduce Table 12.
    EXPECT_GT(r.overall.delta, 0.5);
    EXPECT_LT(r.overall.delta, 0.85);
    EXPECT_EQ(r.overall.degenerate, 0u);
  }
}

}  // namespace
}  // namespace pcm

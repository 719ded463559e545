#include "core/features/pca.h"

#include <gtest/gtest.h>
#include <Eigen/LU>

#include "tests/features/synthetic.h"

namespace pcm {
namespace {

TEST(PcaTest, PlaneHasZeroSmallestEigenvalueAndItsNormal) {
  Rng rng(11);
  const auto points = testing::PlanePoints(500, rng);
  const EigenSystem e = AnalyzePoints(points);
  EXPECT_NEAR(e.l0(), 0.0, 1e-9);
  EXPECT_NEAR(e.values.sum(), 1.0, 1e-12);
  EXPECT_LE(e.l0(), e.l1());
  EXPECT_LE(e.l1(), e.l2());
  const Vec3d normal = Vec3d(-0.3, -0.1, 1).normalized();
  EXPECT_NEAR(std::abs(e.e0().dot(normal)), 1.0, 1e-9);
  EXPECT_NEAR(e.vectors.determinant(), 1.0, 1e-9);
}

TEST(PcaTest, KnownCovarianceOfFourPoints) {
  // Points (±1, 0, 0), (0, ±2, 0): variances 1/2 and 2, so normalised 0, 0.2, 0.8.
  std::vector<Vec3f> points = {{1, 0, 0}, {-1, 0, 0}, {0, 2, 0}, {0, -2, 0}};
  const EigenSystem e = AnalyzePoints(points);
  EXPECT_NEAR(e.l0(), 0.0, 1e-12);
  EXPECT_NEAR(e.l1(), 0.2, 1e-12);
  EXPECT_NEAR(e.l2(), 0.8, 1e-12);
  EXPECT_NEAR(e.spread, 2.5, 1e-12);
  EXPECT_NEAR(std::abs(e.e2().y()), 1.0, 1e-12);
}

TEST(PcaTest, CoincidentPointsGiveZeroValues) {
  std::vector<Vec3f> points(5, Vec3f(3, 3, 3));
  const EigenSystem e = AnalyzePoints(points);
  EXPECT_EQ(e.values, Vec3d::Zero());
  EXPECT_EQ(e.count, 5u);
}

TEST(PcaTest, AccumulatorEqualsDirectAnalysisFarFromOrigin) {
  Rng rng(5);
  auto points = testing::PlanePoints(300, rng);
  for (Vec3f& p : points) p += Vec3f(1000, -2000, 500);
  const EigenSystem direct = AnalyzePoints(points);
  MomentAccumulator moments(Vec3d(1000, -2000, 500));
  moments.Add(std::span<const Vec3f>(points).first(100));
  moments.Add(std::span<const Vec3f>(points).subspan(100));
  const EigenSystem summed = moments.Solve();
  EXPECT_NEAR((summed.mean - direct.mean).norm(), 0, 1e-9);
  EXPECT_NEAR((summed.values - direct.values).norm(), 0, 1e-6);
}

}  // namespace
}  // namespace pcm

#include "core/features/classify.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/features/synthetic.h"

namespace pcm {
namespace {

TEST(ClassifyTest, Table6ThresholdsInOrderAndNearestFallback) {
  ClassifyOptions options;
  auto classify = [&](double l0, double l1, double l2) {
    EigenSystem e;
    e.values = Vec3d(l0, l1, l2);
    return ClassifyEigenSystem(e, options);
  };
  EXPECT_EQ(classify(0.30, 0.33, 0.37).leaf_class, LeafClass::kCorner);
  EXPECT_EQ(classify(0.15, 0.30, 0.55).rule, ClassRule::kCreaseThreshold);
  EXPECT_EQ(classify(0.02, 0.40, 0.58).rule, ClassRule::kFlatThreshold);
  // Corner wins where rules overlap (λ0 ≥ 0.27 and a crease shape).
  EXPECT_EQ(classify(0.27, 0.28, 0.45).leaf_class, LeafClass::kCorner);
  // A gap: λ0 = 0.1 with λ0/λ1 < 0.25: nearest is flat (0.01 away).
  const LeafFeatures gap = classify(0.10, 0.45, 0.45);
  EXPECT_EQ(gap.rule, ClassRule::kNearest);
  EXPECT_EQ(gap.leaf_class, LeafClass::kFlat);
}

TEST(ClassifyTest, SampledPlaneIsFlat) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    Rng rng(seed);
    const auto points = testing::PlanePoints(20, rng);
    EXPECT_EQ(AnalyzeLeaf(points, {}, seed).leaf_class, LeafClass::kFlat) << "seed " << seed;
  }
}

TEST(ClassifyTest, TwoPlanesAt90DegreesAreACrease) {
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    Rng rng(seed);
    const auto points = testing::CreasePoints(20, 1.0f, rng);
    const LeafFeatures f = AnalyzeLeaf(points, {}, seed);
    EXPECT_EQ(f.leaf_class, LeafClass::kCrease) << "seed " << seed;
    EXPECT_EQ(f.fit.plane_count, 2) << "seed " << seed;
  }
}

TEST(ClassifyTest, ThreePlanesAreACornerThoughTable6AloneSaysCrease) {
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    Rng rng(seed);
    const auto points = testing::CornerPoints(21, 1.0f, rng);
    const LeafFeatures f = AnalyzeLeaf(points, {}, seed);
    EXPECT_EQ(f.leaf_class, LeafClass::kCorner) << "seed " << seed;
    EXPECT_EQ(f.fit.plane_count, 3) << "seed " << seed;
    ClassifyOptions no_fit;
    no_fit.use_plane_fit = false;
    EXPECT_EQ(AnalyzeLeaf(points, no_fit, seed).leaf_class, LeafClass::kCrease);
  }
}

TEST(ClassifyTest, FewPointsAreSpecial) {
  Rng rng(1);
  const auto points = testing::PlanePoints(12, rng);
  EXPECT_EQ(AnalyzeLeaf(points, {}, 1).leaf_class, LeafClass::kSpecial);
}

}  // namespace
}  // namespace pcm

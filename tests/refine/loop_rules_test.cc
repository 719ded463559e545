// Loop's stencils on regular configurations (docs/algorithms.md §4).
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "core/refine/loop_rules.h"

namespace pcm {
namespace {

constexpr double kPi = std::numbers::pi;

// A regular fan of k ring points around the origin on a tilted plane through it.
std::vector<Vec3d> RegularFan(int k, const Vec3d& u, const Vec3d& v) {
  std::vector<Vec3d> ring;
  for (int i = 0; i < k; ++i) {
    const double a = 2 * kPi * i / k;
    ring.push_back(std::cos(a) * u + std::sin(a) * v);
  }
  return ring;
}

TEST(LoopRulesTest, InteriorEdgeRuleHasLoopsWeightsAndStaysOnThePlane) {
  const Vec3d u = Vec3d(1, 1, 0).normalized(), v = Vec3d(-1, 1, 2).normalized();
  const Vec3d normal = u.cross(v);
  const std::vector<Vec3d> ring = RegularFan(6, u, v);
  const Vec3d c = Vec3d::Zero();
  for (int i = 0; i < 6; ++i) {
    const Vec3d& p = ring[i];
    const Vec3d& a = ring[(i + 5) % 6];
    const Vec3d& b = ring[(i + 1) % 6];
    const Vec3d e = LoopEdgePoint(c, p, a, b);
    EXPECT_NEAR((e - (0.375 * c + 0.375 * p + 0.125 * a + 0.125 * b)).norm(), 0, 1e-15);
    EXPECT_NEAR(e.dot(normal), 0, 1e-15) << "new point off the plane";
    // On a regular fan the edge point lies on the spoke, at half its length.
    EXPECT_NEAR((e - 0.5 * p).norm(), 0, 1e-15);
  }
}

TEST(LoopRulesTest, VertexRuleUsesWarrensBetaAndKeepsAPlanarCentre) {
  EXPECT_DOUBLE_EQ(WarrenBeta(3), 3.0 / 16);
  EXPECT_DOUBLE_EQ(WarrenBeta(6), 3.0 / 48);
  const Vec3d u = Vec3d::UnitX(), v = Vec3d::UnitY();
  for (int k : {3, 4, 5, 6, 7}) {
    const std::vector<Vec3d> ring = RegularFan(k, u, v);
    const Vec3d c(0.1, -0.2, 0);
    const Vec3d moved = LoopVertexPoint(c, ring);
    const double beta = WarrenBeta(k);
    EXPECT_NEAR((moved - (1 - k * beta) * c).norm(), 0, 1e-15) << "valence " << k;
    EXPECT_NEAR(moved.z(), 0, 1e-15);
  }
  const Vec3d crease = LoopCreaseVertexPoint(Vec3d(0, 0, 0), Vec3d(-1, 0, 0), Vec3d(1, 0, 0));
  EXPECT_NEAR(crease.norm(), 0, 1e-15);
}

TEST(LoopRulesTest, BiermannGammaOnARegularCreaseGivesTheStandardStencil) {
  // A regular crease vertex has 3 triangles on each side: θ = π / 3, γ = 3/8.
  const double theta = SectorTheta(3, /*corner=*/false, 0, false);
  EXPECT_DOUBLE_EQ(theta, kPi / 3);
  EXPECT_NEAR(BiermannGamma(theta), 0.375, 1e-15);
  const Vec3d v(0, 0, 0), w(0, 1, 0), a(-0.8, 0.6, 0.1), b(0.9, 0.5, -0.2);
  const Vec3d e = CreaseAdjacentEdgePoint(v, w, a, b, theta);
  EXPECT_NEAR((e - (0.375 * v + 0.375 * w + 0.125 * a + 0.125 * b)).norm(), 0, 1e-15);
  // The thesis's printed 1/5 would not: γ = 1/2 - cos(π/3) / 5 = 0.4.
  EXPECT_GT(std::abs(0.5 - std::cos(theta) / 5 - 0.375), 0.02);
}

TEST(LoopRulesTest, SectorThetaFollowsTheCornerAngle) {
  EXPECT_DOUBLE_EQ(SectorTheta(2, /*corner=*/true, kPi / 2, /*concave=*/false), kPi / 4);
  EXPECT_DOUBLE_EQ(SectorTheta(2, /*corner=*/true, kPi / 2, /*concave=*/true), kPi / 4);
  EXPECT_DOUBLE_EQ(SectorTheta(4, /*corner=*/false, 0, false), kPi / 4);
  EXPECT_DOUBLE_EQ(MidEdgePoint(Vec3d(0, 0, 0), Vec3d(2, 4, 6)).y(), 2);
}

}  // namespace
}  // namespace pcm

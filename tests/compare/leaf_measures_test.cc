#include "core/compare/leaf_measures.h"

#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "core/base/random.h"
#include "tests/compare/brute_force.h"

namespace pcm {
namespace {

constexpr double kPi = std::numbers::pi;

Plane MakePlane(const Vec3d& normal, const Vec3d& point) {
  return Plane{normal.normalized(), point};
}

TEST(CreaseAngleTest, OpeningAngleOfTwoHalfPlanesWhateverTheNormalSigns) {
  for (double degrees : {20.0, 45.0, 90.0, 135.0, 170.0}) {
    const double theta = degrees * kPi / 180;
    const Vec3d u1 = Vec3d::UnitX(), u2(std::cos(theta), 0, std::sin(theta));
    for (int signs = 0; signs < 4; ++signs) {
      const Plane a = MakePlane((signs & 1 ? -1.0 : 1.0) * u1.cross(Vec3d::UnitY()), 0.5 * u1);
      const Plane b = MakePlane((signs & 2 ? -1.0 : 1.0) * u2.cross(Vec3d::UnitY()), 0.5 * u2);
      EXPECT_NEAR(CreaseAngle(a, b), theta, 1e-12) << degrees << " " << signs;
      EXPECT_NEAR(CreaseAngle(b, a), theta, 1e-12);
    }
  }
}

// The solid angle of the cone spanned by unit vectors v, by Monte Carlo over the sphere.
double MonteCarloSolidAngle(const std::array<Vec3d, 3>& v, int samples, uint64_t seed) {
  Eigen::Matrix3d basis;
  for (int k = 0; k < 3; ++k) basis.col(k) = v[k];
  const Eigen::Matrix3d inverse = basis.inverse();
  Rng rng(seed);
  int inside = 0;
  for (int s = 0; s < samples; ++s) {
    const double z = 2 * rng.Uniform() - 1, phi = 2 * kPi * rng.Uniform();
    const double r = std::sqrt(1 - z * z);
    const Vec3d coefficients = inverse * Vec3d(r * std::cos(phi), r * std::sin(phi), z);
    inside += (coefficients.array() >= 0).all();
  }
  return 4 * kPi * inside / samples;
}

TEST(CornerSolidAngleTest, CubeCornerIsAnEighthOfTheSphere) {
  const Plane x = MakePlane(Vec3d::UnitX(), Vec3d(0, 0.5, 0.5));
  const Plane y = MakePlane(-Vec3d::UnitY(), Vec3d(0.5, 0, 0.5));
  const Plane z = MakePlane(Vec3d::UnitZ(), Vec3d(0.5, 0.5, 0));
  EXPECT_NEAR(CornerSolidAngle(x, y, z), kPi / 2, 1e-12);
}

TEST(CornerSolidAngleTest, RandomTrihedralConesMatchMonteCarlo) {
  Rng rng(71);
  std::printf("corner cones: seed 71\n");
  for (int trial = 0; trial < 12; ++trial) {
    // Edges around an axis, at a random opening: from sharp spikes to nearly flat corners.
    const double spread = 0.3 + 1.1 * rng.Uniform();
    std::array<Vec3d, 3> v;
    for (int k = 0; k < 3; ++k) {
      const double phi = 2 * kPi * k / 3 + 0.5 * rng.Uniform();
      v[k] = Vec3d(std::sin(spread) * std::cos(phi), std::sin(spread) * std::sin(phi),
                   std::cos(spread))
                 .normalized();
    }
    std::array<Plane, 3> faces;
    for (int k = 0; k < 3; ++k) {
      const Vec3d& a = v[(k + 1) % 3];
      const Vec3d& b = v[(k + 2) % 3];
      const double sign = rng.Uniform() < 0.5 ? -1 : 1;
      faces[k] = MakePlane(sign * a.cross(b), 0.4 * (a + b));  // the face's points lie between
    }
    const double exact = CornerSolidAngle(faces[0], faces[1], faces[2]);
    const double monte_carlo = MonteCarloSolidAngle(v, 400'000, 72 + trial);
    EXPECT_NEAR(exact, monte_carlo, 0.02) << "spread " << spread;
  }
}

TEST(CornerSolidAngleTest, DependentNormalsGiveNaN) {
  const Plane a = MakePlane(Vec3d::UnitX(), Vec3d::Zero());
  const Plane b = MakePlane(Vec3d::UnitY(), Vec3d::Zero());
  const Plane c = MakePlane(Vec3d(1, 1, 0), Vec3d::Zero());
  EXPECT_TRUE(std::isnan(CornerSolidAngle(a, b, c)));
}

// Dense points on the given half-planes (origin on the crease) or quarter-planes (a corner).
PointBatch SampleFaces(const std::vector<std::pair<Vec3d, Vec3d>>& spans, size_t per_face,
                       uint64_t seed) {
  Rng rng(seed);
  PointBatch out;
  for (const auto& [u, v] : spans) {
    for (size_t i = 0; i < per_face; ++i) {
      out.Append((rng.Uniform() * u + rng.Uniform() * v).cast<float>());
    }
  }
  return out;
}

std::vector<LeafMeasure> MeasureOneLeaf(PointBatch cloud) {
  OctreeOptions options;
  options.leaf_capacity = 1'000'000;  // one leaf holding everything
  const Octree octree = Octree::Build(cloud, options);
  LeafPointSets sets;
  sets.positions.assign(cloud.positions().begin(), cloud.positions().end());
  sets.offsets = {0, cloud.size()};
  SortWithinLeaves(sets);
  return MeasureLeaves(sets, octree, ClassifyOptions{}, 5);
}

TEST(MeasureLeavesTest, FlatCreaseAndCornerLeaves) {
  const Vec3d x = Vec3d::UnitX(), y = Vec3d::UnitY(), z = Vec3d::UnitZ();
  auto flat = MeasureOneLeaf(SampleFaces({{x, y}}, 300, 81));
  ASSERT_EQ(flat.size(), 1u);
  EXPECT_EQ(flat[0].leaf_class, LeafClass::kFlat);
  EXPECT_NEAR(flat[0].l0, 0, 1e-6);
  EXPECT_EQ(flat[0].points, 300u);

  const double theta = 110 * kPi / 180;
  const Vec3d u(std::cos(theta), 0, std::sin(theta));
  auto crease = MeasureOneLeaf(SampleFaces({{x, y}, {u, y}}, 200, 82));
  EXPECT_EQ(crease[0].leaf_class, LeafClass::kCrease);
  EXPECT_NEAR(crease[0].crease_angle, theta, 2 * kPi / 180);

  auto corner = MeasureOneLeaf(SampleFaces({{x, y}, {y, z}, {z, x}}, 200, 83));
  EXPECT_EQ(corner[0].leaf_class, LeafClass::kCorner);
  EXPECT_NEAR(corner[0].solid_angle, kPi / 2, 0.05);
  std::printf("leaf measures: flat l0 %.2e, crease %.2f deg (true 110), corner %.4f sr (pi/2)\n",
              flat[0].l0, crease[0].crease_angle * 180 / kPi, corner[0].solid_angle);
}

}  // namespace
}  // namespace pcm

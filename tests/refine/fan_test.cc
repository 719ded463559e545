// Virtual triangle fans on regular and irregular neighbourhoods.
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/refine/fan.h"
#include "core/refine/local_surface.h"

namespace pcm {
namespace {

struct Patch {
  std::vector<Vec3f> positions, normals;
  std::vector<Feature> features;
  std::vector<uint32_t> all;
};

// A triangular lattice of spacing 1 on the plane z = 0, centre point first.
Patch Lattice(int rings) {
  Patch p;
  const Vec3f a(1, 0, 0), b(0.5f, std::sqrt(3.0f) / 2, 0);
  p.positions.push_back(Vec3f::Zero());
  for (int i = -rings; i <= rings; ++i) {
    for (int j = -rings; j <= rings; ++j) {
      if ((i != 0 || j != 0) && std::abs(i + j) <= rings) p.positions.push_back(i * a + j * b);
    }
  }
  p.normals.assign(p.positions.size(), Vec3f::UnitZ());
  p.features.assign(p.positions.size(), Feature::kFlat);
  for (uint32_t i = 0; i < p.positions.size(); ++i) p.all.push_back(i);
  return p;
}

TEST(FanTest, ALatticePointsFanIsItsSixNeighboursClosed) {
  const Patch p = Lattice(3);
  FanBuilder builder;
  const Fan fan = builder.Build(0, p.positions, p.normals, p.features, p.all);
  ASSERT_EQ(fan.size, 6);
  EXPECT_EQ(fan.open, 0) << "a regular interior fan has no open gap";
  for (int k = 0; k < fan.size; ++k) {
    EXPECT_NEAR(p.positions[fan.ring[k]].norm(), 1.0f, 1e-6f);
    // By angle: consecutive ring points are 60° apart.
    const Vec3f x = p.positions[fan.ring[k]], y = p.positions[fan.ring[(k + 1) % 6]];
    EXPECT_NEAR(std::acos(x.dot(y)), std::numbers::pi / 3, 1e-5);
  }
}

TEST(FanTest, ABoundaryPointsFanIsOpenAndTheOtherSideIsIgnored) {
  Patch p = Lattice(3);
  // Keep the half plane y >= 0: the centre is on the boundary.
  Patch half;
  for (size_t i = 0; i < p.positions.size(); ++i) {
    if (p.positions[i].y() >= -1e-6f) {
      half.positions.push_back(p.positions[i]);
      half.normals.push_back(Vec3f::UnitZ());
      half.features.push_back(Feature::kFlat);
    }
  }
  // A sheet half a spacing below, facing the other way (a thin part), must not join the fan.
  for (const Vec3f& q : std::vector<Vec3f>(half.positions)) {
    half.positions.push_back(q - Vec3f(0, 0, 0.5f));
    half.normals.push_back(-Vec3f::UnitZ());
    half.features.push_back(Feature::kFlat);
  }
  for (uint32_t i = 0; i < half.positions.size(); ++i) half.all.push_back(i);
  FanBuilder builder;
  const Fan fan = builder.Build(0, half.positions, half.normals, half.features, half.all);
  ASSERT_EQ(fan.size, 4);
  int open = 0;
  for (int k = 0; k < fan.size; ++k) {
    open += fan.GapOpen(k);
    EXPECT_GT(half.normals[fan.ring[k]].z(), 0) << "a point of the other sheet joined";
  }
  EXPECT_EQ(open, 1) << "the 180° gap below the boundary holds no triangle";
}

TEST(FanTest, LocalSurfaceFitsAQuadricExactly) {
  // z = 0.3 x² - 0.2 xy + 0.1 y², sampled around the origin.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  std::vector<Vec3d> points;
  auto height = [](double x, double y) { return 0.3 * x * x - 0.2 * x * y + 0.1 * y * y; };
  for (int i = 0; i < 20; ++i) {
    const double x = u(rng), y = u(rng);
    points.emplace_back(x, y, height(x, y));
  }
  const LocalSurface s = LocalSurface::Fit(Vec3d::Zero(), Vec3d::UnitZ(), points);
  const Vec3d q(0.03, -0.04, 0.5);
  const Vec3d on = s.Project(q);
  EXPECT_NEAR(on.z(), height(0.03, -0.04), 1e-9);  // up to the fit's tiny ridge term
  EXPECT_NEAR(on.x(), 0.03, 1e-12);
  const Vec3d n = s.NormalAt(on);
  const Vec3d expected =
      Vec3d(-(0.6 * 0.03 - 0.2 * -0.04), -(-0.2 * 0.03 + 0.2 * -0.04), 1).normalized();
  EXPECT_NEAR((n - expected).norm(), 0, 1e-9);
}

}  // namespace
}  // namespace pcm

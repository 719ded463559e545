// Where a crease leaf's feature points go: on a sharp crease (a machined edge: every point on one
// of two planes) onto the fitted line itself; on a rounded one (a curved model's crease), whose
// fitted line runs outside the surface, the leaf's input points nearest that line.
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/features/classify.h"
#include "core/simplify/leaf_selection.h"

namespace pcm {
namespace {

// A roof over [-1, 1]²: z = -|x| (sharp) or its rounding z = ρ - sqrt(x² + ρ²) (ρ > 0), ridge
// along y. Points on a jittered grid, seeded.
std::vector<Vec3f> Roof(float rounding) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> jitter(-0.04f, 0.04f);
  std::vector<Vec3f> points;
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 5; ++j) {
      const float x = -0.9f + 0.257f * i + jitter(rng), y = -0.8f + 0.4f * j + jitter(rng);
      const float z =
          rounding > 0 ? rounding - std::sqrt(x * x + rounding * rounding) : -std::abs(x);
      points.emplace_back(x, y, z);
    }
  }
  return points;
}

PointBatch Select(const std::vector<Vec3f>& points, uint32_t keep) {
  const LeafFeatures features = AnalyzeLeaf(points, ClassifyOptions{}, 11);
  EXPECT_EQ(features.leaf_class, LeafClass::kCrease);
  EXPECT_EQ(features.fit.plane_count, 2);
  PointBatch out(Attributes{.normals = true, .features = true});
  SelectLeafPoints(points, MakeLeafGeometry(features), keep, 1, out);
  EXPECT_EQ(out.size(), keep);
  return out;
}

bool IsInputPoint(const std::vector<Vec3f>& points, const Vec3f& p) {
  return std::find(points.begin(), points.end(), p) != points.end();
}

TEST(LeafSelectionTest, SharpCreaseKeepsPointsOnItsLine) {
  const std::vector<Vec3f> points = Roof(0);
  const PointBatch out = Select(points, 6);
  int on_line = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    if (out.features()[i] != Feature::kCrease) continue;
    ++on_line;
    EXPECT_NEAR(out.positions()[i].x(), 0, 1e-5);
    EXPECT_NEAR(out.positions()[i].z(), 0, 1e-5);
  }
  EXPECT_EQ(on_line, 4);  // two thirds of 6
}

TEST(LeafSelectionTest, RoundedCreaseKeepsTheInputPointsNearestItsLine) {
  const std::vector<Vec3f> points = Roof(0.05f);
  const PointBatch out = Select(points, 6);
  // The input points nearest the ridge line x = 0, one a half of the ridge's length.
  float nearest_off_ridge = 1;
  for (const Vec3f& p : points) nearest_off_ridge = std::min(nearest_off_ridge, std::abs(p.x()));
  int on_ridge = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    EXPECT_TRUE(IsInputPoint(points, out.positions()[i])) << "point " << i;
    if (out.features()[i] != Feature::kCrease) continue;
    ++on_ridge;
    // The fitted line lies about ρ above the rounded ridge; the kept points lie on the surface.
    const Vec3f p = out.positions()[i];
    EXPECT_LE(std::abs(p.x()), 3 * nearest_off_ridge + 0.05f);
    EXPECT_NEAR(p.z(), 0.05f - std::sqrt(p.x() * p.x() + 0.05f * 0.05f), 1e-6);
  }
  EXPECT_EQ(on_ridge, 4);
}

}  // namespace
}  // namespace pcm

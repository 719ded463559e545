#include "core/render/splat.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/base/random.h"

namespace pcm {
namespace {

float Median(std::vector<float> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// n points uniformly random on the unit square in a tilted plane (so no voxel axis is special).
std::vector<Vec3f> RandomPlane(size_t n, uint64_t seed) {
  Rng rng(seed);
  const Vec3f a = Vec3f(1, 0, 0.3f).normalized(), b = a.cross(Vec3f(0.2f, 1, 0.4f)).normalized();
  std::vector<Vec3f> points;
  for (size_t i = 0; i < n; ++i) {
    points.push_back(float(rng.Uniform()) * a + float(rng.Uniform()) * b);
  }
  return points;
}

TEST(EstimateSpacingTest, RegularGridGivesItsPitch) {
  std::vector<Vec3f> points;
  for (int i = 0; i < 200; ++i) {
    for (int j = 0; j < 200; ++j) points.push_back(Vec3f(i * 0.01f, j * 0.01f, 0));
  }
  const std::vector<float> s = EstimateSpacing(points);
  EXPECT_NEAR(Median(s), 0.01f, 0.002f);
}

TEST(EstimateSpacingTest, RandomPlaneGivesSqrtAreaPerPointAndScalesWithDensity) {
  constexpr uint64_t kSeed = 5;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  const std::vector<float> dense = EstimateSpacing(RandomPlane(100'000, kSeed));
  const std::vector<float> sparse = EstimateSpacing(RandomPlane(10'000, kSeed));
  EXPECT_NEAR(Median(dense), std::sqrt(1.0f / 100'000), 0.25f * std::sqrt(1.0f / 100'000));
  EXPECT_NEAR(Median(sparse), std::sqrt(1.0f / 10'000), 0.25f * std::sqrt(1.0f / 10'000));
}

TEST(EstimateSpacingTest, DenserPartsGetSmallerSpacing) {
  // The left half of the square holds 9 times the points of the right half.
  Rng rng(11);
  std::vector<Vec3f> points;
  for (int i = 0; i < 50'000; ++i) {
    const float x = i % 10 == 0 ? 0.5f + 0.5f * float(rng.Uniform()) : 0.5f * float(rng.Uniform());
    points.push_back(Vec3f(x, float(rng.Uniform()), 0));
  }
  const std::vector<float> s = EstimateSpacing(points);
  std::vector<float> left, right;
  for (size_t i = 0; i < points.size(); ++i) {
    if (points[i].x() < 0.4f) left.push_back(s[i]);
    if (points[i].x() > 0.6f) right.push_back(s[i]);
  }
  EXPECT_NEAR(Median(right) / Median(left), 3.0f, 0.5f);  // √9
}

TEST(EstimateSpacingTest, DegenerateInputGetsZero) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(EstimateSpacing(std::vector<Vec3f>{}).size(), 0u);
  EXPECT_EQ(EstimateSpacing(std::vector<Vec3f>{Vec3f(1, 2, 3)}), std::vector<float>{0});
  EXPECT_EQ(EstimateSpacing(std::vector<Vec3f>(3, Vec3f(1, 2, 3))), std::vector<float>(3, 0));
  std::vector<Vec3f> points = RandomPlane(1000, 2);
  points[10] = Vec3f(nan, 0, 0);
  const std::vector<float> s = EstimateSpacing(points);
  EXPECT_EQ(s[10], 0);
  EXPECT_GT(s[11], 0);
}

TEST(SplatCanvasTest, NearerWinsAndTiesKeepTheFirst) {
  SplatCanvas canvas(10, 10);
  EXPECT_FALSE(canvas.covered(5, 5));
  canvas.Draw({5.5f, 5.5f, 1.0f, 0.5f, Rgb{1, 0, 0}});
  canvas.Draw({5.5f, 5.5f, 1.0f, 0.5f, Rgb{2, 0, 0}});  // same depth: stays 1
  EXPECT_EQ(canvas.color(5, 5), (Rgb{1, 0, 0}));
  canvas.Draw({5.5f, 5.5f, 0.5f, 0.5f, Rgb{3, 0, 0}});  // farther
  EXPECT_EQ(canvas.color(5, 5), (Rgb{1, 0, 0}));
  canvas.Draw({5.5f, 5.5f, 2.0f, 0.5f, Rgb{4, 0, 0}});  // nearer
  EXPECT_EQ(canvas.color(5, 5), (Rgb{4, 0, 0}));
}

TEST(SplatCanvasTest, DiscCoversAboutPiRSquaredAndTheCentrePixel) {
  SplatCanvas canvas(64, 64);
  canvas.Draw({32.3f, 31.8f, 0, 10, Rgb{9, 9, 9}});
  int covered = 0;
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      if (!canvas.covered(x, y)) continue;
      ++covered;
      EXPECT_LE(std::hypot(x + 0.5f - 32.3f, y + 0.5f - 31.8f), 10.0f);
    }
  }
  EXPECT_NEAR(covered, M_PI * 100, 12);
  // A tiny splat at a pixel corner still draws the pixel holding it.
  canvas.Draw({3.99f, 3.99f, 0, 0.01f, Rgb{1, 1, 1}});
  EXPECT_TRUE(canvas.covered(3, 3));
}

TEST(SplatCanvasTest, ClipsAtTheEdgesAndIgnoresFarAwayAndNanSplats) {
  SplatCanvas canvas(8, 8);
  canvas.Draw({-1, -1, 0, 3, Rgb{5, 5, 5}});
  EXPECT_TRUE(canvas.covered(0, 0));
  canvas.Draw({1e30f, 3, 0, 3, Rgb{5, 5, 5}});
  canvas.Draw({std::numeric_limits<float>::quiet_NaN(), 3, 0, 3, Rgb{5, 5, 5}});
  EXPECT_FALSE(canvas.covered(7, 3));
  Image image(10, 10, Rgb{255, 255, 255});
  canvas.CopyTo(image, 5, 5);
  EXPECT_EQ(image.at(5, 5), (Rgb{5, 5, 5}));
  EXPECT_EQ(image.at(4, 4), (Rgb{255, 255, 255}));
  EXPECT_EQ(image.at(9, 9), (Rgb{255, 255, 255}));
}

TEST(SplatCanvasTest, DrawAllMatchesDrawingOneByOne) {
  // Many overlapping splats of few depths (so ties happen), some across band borders and edges.
  constexpr uint64_t kSeed = 21;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  Rng rng(kSeed);
  std::vector<Splat> splats;
  for (int i = 0; i < 20'000; ++i) {
    splats.push_back({float(rng.Uniform() * 140 - 10), float(rng.Uniform() * 120 - 10),
                      float(rng.Below(4)), float(rng.Uniform() * 6),
                      Rgb{uint8_t(i), uint8_t(i >> 8), uint8_t(i >> 16)}});
  }
  SplatCanvas one_by_one(120, 100), all(120, 100);
  for (const Splat& s : splats) one_by_one.Draw(s);
  all.DrawAll(splats);
  for (int y = 0; y < 100; ++y) {
    for (int x = 0; x < 120; ++x) {
      ASSERT_EQ(all.covered(x, y), one_by_one.covered(x, y)) << x << "," << y;
      ASSERT_EQ(all.color(x, y), one_by_one.color(x, y)) << x << "," << y;
    }
  }
  all.Clear();
  EXPECT_FALSE(all.covered(60, 50));
}

}  // namespace
}  // namespace pcm

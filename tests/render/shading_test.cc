#include "core/render/shading.h"

#include <gtest/gtest.h>

namespace pcm {
namespace {

TEST(ShadingTest, FeaturePaletteIsDistinct) {
  EXPECT_NE(FeatureColor(Feature::kFlat), FeatureColor(Feature::kCrease));
  EXPECT_NE(FeatureColor(Feature::kFlat), FeatureColor(Feature::kCorner));
  EXPECT_NE(FeatureColor(Feature::kCrease), FeatureColor(Feature::kCorner));
}

TEST(ShadingTest, HeightRampRunsFromVioletToYellowAndClamps) {
  EXPECT_EQ(HeightColor(0), (Rgb{68, 1, 84}));
  EXPECT_EQ(HeightColor(1), (Rgb{253, 231, 37}));
  EXPECT_EQ(HeightColor(-3), HeightColor(0));
  EXPECT_EQ(HeightColor(7), HeightColor(1));
  EXPECT_EQ(HeightColor(std::numeric_limits<float>::quiet_NaN()), HeightColor(0));
  // Brightness (green) rises along the ramp.
  for (float t = 0; t < 1; t += 0.05f) EXPECT_LE(HeightColor(t).g, HeightColor(t + 0.05f).g);
}

TEST(ShadingTest, NormalColours) {
  EXPECT_EQ(NormalColor(Vec3f(0, 0, 1)), (Rgb{128, 128, 255}));
  EXPECT_EQ(NormalColor(Vec3f(-2, 0, 0)), (Rgb{0, 128, 128}));  // normalised first
  EXPECT_EQ(NormalColor(Vec3f::Zero()), (Rgb{128, 128, 128}));
}

TEST(ShadingTest, LambertIsTwoSidedAndBrightestTowardTheLight) {
  const OrthoCamera camera = CameraFrame(View::kFront, UpAxis::kZ);
  const Lambert lambert(camera);
  const Vec3f facing = camera.toward;
  EXPECT_FLOAT_EQ(lambert.Intensity(facing), lambert.Intensity(-facing));
  EXPECT_GT(lambert.Intensity(facing), 0.8f);
  // The light is at the upper left: a normal tilted that way is brighter than one tilted away.
  const Vec3f upper_left = (camera.toward + 0.5f * camera.up - 0.4f * camera.right).normalized();
  const Vec3f lower_right = (camera.toward - 0.5f * camera.up + 0.4f * camera.right).normalized();
  EXPECT_GT(lambert.Intensity(upper_left), lambert.Intensity(lower_right));
  EXPECT_GE(lambert.Intensity(camera.right), kAmbient);
  EXPECT_EQ(lambert.Intensity(Vec3f::Zero()), 1);
}

TEST(ShadingTest, DepthCueAndScaling) {
  OrthoCamera camera;
  camera.depth_min = -2;
  camera.depth_max = 2;
  EXPECT_FLOAT_EQ(DepthIntensity(2, camera), 1);
  EXPECT_FLOAT_EQ(DepthIntensity(-2, camera), 0.45f);
  EXPECT_EQ(Scaled(Rgb{200, 100, 10}, 0.5f), (Rgb{100, 50, 5}));
  EXPECT_EQ(Scaled(Rgb{200, 100, 10}, 3), (Rgb{200, 100, 10}));
}

}  // namespace
}  // namespace pcm

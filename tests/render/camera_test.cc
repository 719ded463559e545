#include "core/render/camera.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <limits>

namespace pcm {
namespace {

constexpr View kViews[] = {View::kFront, View::kSide, View::kTop, View::kIso};
constexpr UpAxis kUps[] = {UpAxis::kZ, UpAxis::kY};

TEST(CameraTest, FramesAreOrthonormalAndRightHanded) {
  for (View view : kViews) {
    for (UpAxis up : kUps) {
      SCOPED_TRACE(std::string(ViewName(view)) + " up " + UpAxisName(up));
      const OrthoCamera c = CameraFrame(view, up);
      EXPECT_NEAR(c.right.norm(), 1, 1e-6);
      EXPECT_NEAR(c.up.norm(), 1, 1e-6);
      EXPECT_NEAR(c.toward.norm(), 1, 1e-6);
      EXPECT_NEAR(c.right.dot(c.up), 0, 1e-6);
      EXPECT_NEAR(c.right.dot(c.toward), 0, 1e-6);
      EXPECT_LT((c.right.cross(c.up) - c.toward).norm(), 1e-6);
    }
  }
}

TEST(CameraTest, ViewsLookFromTheDocumentedSides) {
  const OrthoCamera front = CameraFrame(View::kFront, UpAxis::kZ);
  EXPECT_EQ(front.right, Vec3f(1, 0, 0));
  EXPECT_EQ(front.up, Vec3f(0, 0, 1));
  EXPECT_EQ(front.toward, Vec3f(0, -1, 0));
  const OrthoCamera side = CameraFrame(View::kSide, UpAxis::kZ);
  EXPECT_EQ(side.toward, Vec3f(1, 0, 0));
  EXPECT_EQ(side.right, Vec3f(0, 1, 0));
  const OrthoCamera top = CameraFrame(View::kTop, UpAxis::kZ);
  EXPECT_EQ(top.toward, Vec3f(0, 0, 1));
  EXPECT_EQ(top.up, Vec3f(0, 1, 0));
  // The Y-up front view looks at a Y-up model's +Z face (the bunny's face) with Y up on screen.
  const OrthoCamera front_y = CameraFrame(View::kFront, UpAxis::kY);
  EXPECT_EQ(front_y.toward, Vec3f(0, 0, 1));
  EXPECT_EQ(front_y.up, Vec3f(0, 1, 0));
  EXPECT_EQ(front_y.right, Vec3f(1, 0, 0));
  // Iso: from the right, the front and above; the up axis still points up on screen.
  const OrthoCamera iso = CameraFrame(View::kIso, UpAxis::kZ);
  EXPECT_GT(iso.toward.x(), 0);
  EXPECT_LT(iso.toward.y(), 0);
  EXPECT_GT(iso.toward.z(), 0);
  EXPECT_GT(iso.up.z(), 0.8f);
  EXPECT_NEAR(iso.right.z(), 0, 1e-6);
}

TEST(CameraTest, FitPutsTheExtremesOnTheViewportEdgesAndKeepsTheAspect) {
  PointBatch cloud;
  cloud.Append(Vec3f(0, 5, 0));
  cloud.Append(Vec3f(4, 7, 1));
  cloud.Append(Vec3f(2, 6, 0.5f));
  cloud.Append(Vec3f(std::numeric_limits<float>::quiet_NaN(), 0, 0));  // ignored
  const PointBatch* clouds[] = {&cloud};
  const Viewport viewport{10, 20, 200, 100};
  const OrthoCamera c = FitCamera(clouds, View::kFront, UpAxis::kZ, viewport);
  // 4 × 1 world units into 200 × 100 pixels: the width decides, 50 px a unit.
  EXPECT_FLOAT_EQ(c.scale, 50);
  const ScreenPoint a = c.Project(Vec3f(0, 5, 0)), b = c.Project(Vec3f(4, 7, 1));
  EXPECT_FLOAT_EQ(a.x, 10);
  EXPECT_FLOAT_EQ(b.x, 210);
  EXPECT_FLOAT_EQ(a.y, 70 + 25);  // centred vertically, z = 0 below z = 1
  EXPECT_FLOAT_EQ(b.y, 70 - 25);
  // Depth grows toward the viewer, who is at -Y.
  EXPECT_GT(a.depth, b.depth);
  EXPECT_FLOAT_EQ(c.depth_min, -7);
  EXPECT_FLOAT_EQ(c.depth_max, -5);
}

TEST(CameraTest, FitOfASinglePointCentresIt) {
  PointBatch cloud;
  cloud.Append(Vec3f(1, 2, 3));
  const PointBatch* clouds[] = {&cloud};
  const OrthoCamera c = FitCamera(clouds, View::kIso, UpAxis::kY, Viewport{0, 0, 64, 32});
  EXPECT_GT(c.scale, 0);
  const ScreenPoint s = c.Project(Vec3f(1, 2, 3));
  EXPECT_FLOAT_EQ(s.x, 32);
  EXPECT_FLOAT_EQ(s.y, 16);
}

}  // namespace
}  // namespace pcm

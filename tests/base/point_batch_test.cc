#include "core/geometry/point_batch.h"

#include <gtest/gtest.h>

#include "core/geometry/box.h"

namespace pcm {
namespace {

TEST(PointBatchTest, AppendAndSwapKeepAttributesTogether) {
  PointBatch batch(Attributes{.normals = true, .features = true});
  batch.Append(Vec3f(1, 2, 3), Vec3f(0, 0, 1), Feature::kCrease);
  batch.Append(Vec3f(4, 5, 6), Vec3f(1, 0, 0), Feature::kCorner);
  batch.Swap(0, 1);
  EXPECT_EQ(batch.positions()[0], Vec3f(4, 5, 6));
  EXPECT_EQ(batch.normals()[0], Vec3f(1, 0, 0));
  EXPECT_EQ(batch.features()[0], Feature::kCorner);
  EXPECT_EQ(batch.features()[1], Feature::kCrease);
}

TEST(PointBatchTest, AppendFromFillsMissingAttributesWithDefaults) {
  PointBatch plain;
  plain.Append(Vec3f(1, 1, 1));
  PointBatch rich(Attributes{.normals = true, .features = true});
  rich.AppendAll(plain);
  ASSERT_EQ(rich.size(), 1u);
  EXPECT_EQ(rich.normals()[0], Vec3f::Zero());
  EXPECT_EQ(rich.features()[0], Feature::kFlat);
}

TEST(BoxTest, BoundingBoxAndDiagonal) {
  std::vector<Vec3f> points = {Vec3f(0, 0, 0), Vec3f(3, 4, 0), Vec3f(1, 1, 12)};
  Box3f box = BoundingBox(points);
  EXPECT_EQ(box.min, Vec3f(0, 0, 0));
  EXPECT_EQ(box.max, Vec3f(3, 4, 12));
  EXPECT_FLOAT_EQ(box.Diagonal(), 13.0f);
  EXPECT_TRUE(Box3f().IsEmpty());
  EXPECT_FLOAT_EQ(Box3f().Diagonal(), 0.0f);
}

}  // namespace
}  // namespace pcm

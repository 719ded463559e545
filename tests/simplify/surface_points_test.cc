// Kept points lie on the surface: ground truth from the mesh the dense cloud was sampled from. A
// feature point placed on a fitted crease line or apex lies off a rounded feature, so on curved
// models feature leaves keep their input points nearest those places, while on a machined part's
// sharp creases the placed points stay on the edge.
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "core/compare/mesh_distance.h"
#include "core/geometry/kd_tree.h"
#include "core/simplify/simplify.h"
#include "tests/support/models.h"

namespace pcm {
namespace {

struct SurfaceScores {
  double mean_distance = 0;  // of the kept points to the mesh, over the diagonal
  size_t feature_points = 0;
  size_t feature_points_not_input = 0;
};

SurfaceScores Score(const testing::SampledModel& model, const PointBatch& kept, float diagonal) {
  auto bvh = TriangleBvh::Build(model.mesh);
  EXPECT_TRUE(bvh.ok());
  const auto dense = model.samples.points.positions();
  const PointKdTree dense_tree(dense);
  SurfaceScores s;
  for (size_t i = 0; i < kept.size(); ++i) {
    const Vec3f p = kept.positions()[i];
    s.mean_distance += std::sqrt(bvh->Closest(p).distance_sq) / diagonal;
    if (kept.features()[i] != Feature::kFlat) {
      ++s.feature_points;
      s.feature_points_not_input += dense_tree.Nearest(p).distance != 0;
    }
  }
  s.mean_distance /= double(kept.size());
  return s;
}

// `name` sampled at 1 M points and simplified to 10 %, scored and printed.
SurfaceScores SimplifyAndScore(const std::string& name) {
  const auto model = testing::SampleModel(name, 1'000'000, 7);
  const float diagonal = BoundingBox(model.samples.points.positions()).Diagonal();
  PointBatch cloud;
  cloud.AppendAll(model.samples.points);
  SimplifyOptions options;
  options.rate = 0.1;
  auto ours = Simplify(std::move(cloud), options);
  EXPECT_TRUE(ours.ok());
  const SurfaceScores s = Score(model, ours->points, diagonal);
  std::printf(
      "%s 1M -> 10 %%: mean distance to the mesh %.3e of the diagonal; %zu feature"
      " points, %zu not input points\n",
      name.c_str(), s.mean_distance, s.feature_points, s.feature_points_not_input);
  return s;
}

TEST(SurfacePointsTest, CurvedModelKeepsInputPointsOnItsSurface) {
  const SurfaceScores s = SimplifyAndScore("bunny.off");
  // Measured 3.3e-9 (float rounding of sampled points); 7.9e-7 when crease points were placed
  // on the fitted lines of the bunny's rounded creases.
  EXPECT_LE(s.mean_distance, 1e-8);
  EXPECT_GT(s.feature_points, 100u);
  EXPECT_EQ(s.feature_points_not_input, 0u);
}

TEST(SurfacePointsTest, MachinedPartKeepsPlacedPointsOnItsSharpCreases) {
  const SurfaceScores s = SimplifyAndScore("fandisk.off");
  // Sharp creases keep points on their fitted lines (measured: 3,171 of 8,504 feature points; the
  // rest lie on fandisk's curved faces or where its creases round off), within the fit's error of
  // the mesh (mean 9.9e-9 over all kept points).
  EXPECT_GT(s.feature_points_not_input, s.feature_points / 4);
  EXPECT_LE(s.mean_distance, 2e-8);
}

}  // namespace
}  // namespace pcm

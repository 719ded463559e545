// The round trip users make: simplify a dense scan to 10 %, refine it back to 100 %, and measure
// against the dense cloud and the mesh it was sampled from, beside a naive densification.
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "core/compare/cloud_distances.h"
#include "core/compare/compare.h"
#include "core/compare/mesh_distance.h"
#include "core/geometry/box.h"
#include "core/geometry/kd_tree.h"
#include "core/refine/refine.h"
#include "core/simplify/simplify.h"
#include "tests/support/models.h"

namespace pcm {
namespace {

// The naive baseline: each compact point and random points on its local tangent disc (PCA of its
// 8 nearest compact points; radius its mean neighbour distance), to `target` points in all.
PointBatch TangentDiscs(const PointBatch& compact, size_t target, uint64_t seed) {
  const auto points = compact.positions();
  const PointKdTree tree(points);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> unit(0, 1);
  PointBatch out;
  out.AppendAll(compact);
  const double per_point = double(target - points.size()) / points.size();
  double owed = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const auto near = tree.Nearest(points[i], 9);
    Vec3d mean = Vec3d::Zero();
    for (const auto& n : near) mean += points[n.index].cast<double>();
    mean /= near.size();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    double radius = 0;
    for (const auto& n : near) {
      const Vec3d d = points[n.index].cast<double>() - mean;
      cov += d * d.transpose();
      radius += n.distance;
    }
    radius /= near.size() - 1;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    const Vec3f t1 = eig.eigenvectors().col(2).cast<float>();
    const Vec3f t2 = eig.eigenvectors().col(1).cast<float>();
    owed += per_point;
    for (; owed >= 1 && out.size() < target; owed -= 1) {
      const float r = float(radius) * std::sqrt(unit(rng)), a = 6.2831853f * unit(rng);
      out.Append(points[i] + r * std::cos(a) * t1 + r * std::sin(a) * t2);
    }
  }
  while (out.size() < target) out.Append(points[out.size() % points.size()]);
  return out;
}

struct Scores {
  double chamfer = 0;  // symmetric, to the dense cloud, / diagonal
  double mesh_mean = 0;
};

Scores Score(std::span<const Vec3f> dense, std::span<const Vec3f> cloud, const TriangleBvh& bvh,
             double diagonal) {
  Scores s;
  const PointKdTree to_dense(dense), to_cloud(cloud);
  double there = 0, back = 0;
  for (const Vec3f& p : cloud) there += to_dense.Nearest(p).distance;
  for (const Vec3f& p : dense) back += to_cloud.Nearest(p).distance;
  s.chamfer = 0.5 * (there / cloud.size() + back / dense.size()) / diagonal;
  s.mesh_mean = DistancesToMesh(bvh, cloud, diagonal).normalised.mean;
  return s;
}

class RoundTripTest : public ::testing::TestWithParam<const char*> {};

TEST_P(RoundTripTest, RefinedBackToFullDensityBeatsTheCompactAndTheNaiveClouds) {
  const std::string name = GetParam();
  constexpr size_t kPoints = 1'000'000;
  const auto model = testing::SampleModel(name, kPoints, 7);
  const auto dense = model.samples.points.positions();
  const double diagonal = BoundingBox(dense).Diagonal();
  PointBatch cloud;
  cloud.AppendAll(model.samples.points);
  SimplifyOptions simplify;
  simplify.rate = 0.1;
  auto compact = Simplify(std::move(cloud), simplify);
  ASSERT_TRUE(compact.ok());
  RefineOptions options;
  options.rate = 1.0;
  options.original_points = kPoints;
  auto refined = Refine(compact->points.Clone(), options);
  ASSERT_TRUE(refined.ok()) << refined.status().ToString();
  const size_t out = refined->points.size();
  EXPECT_NEAR(double(out), double(kPoints), 0.02 * kPoints);

  auto bvh = TriangleBvh::Build(model.mesh);
  ASSERT_TRUE(bvh.ok());
  const Scores c = Score(dense, compact->points.positions(), *bvh, diagonal);
  const Scores r = Score(dense, refined->points.positions(), *bvh, diagonal);
  const PointBatch naive_cloud = TangentDiscs(compact->points, out, 11);
  const Scores n = Score(dense, naive_cloud.positions(), *bvh, diagonal);
  std::printf("%s 1M -> 10 %% -> %zu points in %zu rounds (%.2f s), extent change %+.2e\n",
              name.c_str(), out, refined->stats.rounds.size(), refined->stats.seconds,
              refined->stats.extent_change);
  std::printf("  Chamfer / diagonal: compact %.3e, refined %.3e, naive %.3e\n", c.chamfer,
              r.chamfer, n.chamfer);
  std::printf("  mean distance to the mesh / diagonal: compact %.2e, refined %.2e, naive %.2e\n",
              c.mesh_mean, r.mesh_mean, n.mesh_mean);
  EXPECT_LT(r.chamfer, c.chamfer);
  EXPECT_LE(r.chamfer, n.chamfer);
  EXPECT_LE(r.mesh_mean, 5e-5);
  EXPECT_LT(r.mesh_mean, n.mesh_mean);
  EXPECT_LT(std::abs(refined->stats.extent_change), 0.005);

  if (name == "fandisk.off") {
    // Features kept (thesis Table 14: few creases, no corners lost), counted as the thesis does.
    RefinedCompareOptions compare;
    auto report = CompareRefined(dense, refined->points.positions(), compare);
    ASSERT_TRUE(report.ok());
    const auto& rep = *report;
    const int crease = static_cast<int>(Feature::kCrease);
    const int corner = static_cast<int>(Feature::kCorner);
    const double crease_missed =
        double(rep.missed[crease]) / std::max<uint64_t>(1, rep.original_leaves_by_class[crease]);
    std::printf("  feature leaves: crease %lu -> %lu, corner %lu -> %lu\n",
                (unsigned long)rep.original_leaves_by_class[crease],
                (unsigned long)rep.test_leaves_by_class[crease],
                (unsigned long)rep.original_leaves_by_class[corner],
                (unsigned long)rep.test_leaves_by_class[corner]);
    EXPECT_LE(crease_missed, 0.10);
    EXPECT_LE(rep.missed[corner], int64_t(rep.original_leaves_by_class[corner] / 4));
  }
}

INSTANTIATE_TEST_SUITE_P(
    BundledModels, RoundTripTest, ::testing::Values("bunny.off", "fandisk.off"),
    [](const auto& info) {
      return std::string(info.param).substr(0, std::string(info.param).find('.'));
    });

}  // namespace
}  // namespace pcm

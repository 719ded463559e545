#include "core/compare/cloud_distances.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "core/features/pca.h"
#include "core/geometry/box.h"
#include "tests/compare/brute_force.h"

namespace pcm {
namespace {

using testing::BruteForceNearest;
using testing::RandomPoints;

// Everything ComputeCloudMetrics needs, from scratch.
struct Clouds {
  std::vector<Vec3f> reference, test, normals;
  double diagonal = 0;

  CloudMetrics Run() const {
    const PointKdTree rt(reference), tt(test);
    return ComputeCloudMetrics(reference, test, normals, MatchNearest(rt, reference, test),
                               MatchNearest(tt, test, reference), diagonal);
  }
};

std::vector<Vec3f> RandomUnitVectors(size_t n, uint64_t seed) {
  std::vector<Vec3f> v = RandomPoints(n, seed);
  for (Vec3f& x : v) x = (x - Vec3f::Constant(0.5f)).normalized();
  return v;
}

TEST(MatchNearestTest, EqualsBruteForce) {
  const auto targets = RandomPoints(2000, 11), queries = RandomPoints(3000, 12);
  const PointKdTree tree(targets);
  const NearestMatch match = MatchNearest(tree, targets, queries);
  ASSERT_EQ(match.index.size(), queries.size());
  for (size_t i = 0; i < queries.size(); ++i) {
    const auto brute = BruteForceNearest(queries[i], targets);
    // Ties aside the index is the brute-force one; the distance always is.
    EXPECT_NEAR(match.distance_sq[i], brute.distance_sq, 1e-6 * brute.distance_sq + 1e-15) << i;
    EXPECT_DOUBLE_EQ(
        match.distance_sq[i],
        (queries[i].cast<double>() - targets[match.index[i]].cast<double>()).squaredNorm());
  }
}

TEST(CloudMetricsTest, EveryMetricEqualsBruteForce) {
  Clouds s;
  s.reference = RandomPoints(1500, 21, 2.0f);
  s.test = RandomPoints(1100, 22, 2.0f);
  for (Vec3f& p : s.test) p += Vec3f(0.1f, -0.05f, 0.02f);
  s.normals = RandomUnitVectors(s.reference.size(), 23);
  s.diagonal = BoundingBox(s.reference).Diagonal();
  const CloudMetrics m = s.Run();

  // Brute force, both ways.
  double t2r_sum = 0, t2r_sq = 0, t2r_max = 0, t2r_plane = 0;
  for (const Vec3f& t : s.test) {
    const auto nn = BruteForceNearest(t, s.reference);
    t2r_sum += std::sqrt(nn.distance_sq);
    t2r_sq += nn.distance_sq;
    t2r_max = std::max(t2r_max, std::sqrt(nn.distance_sq));
    const double e = (t.cast<double>() - s.reference[nn.index].cast<double>())
                         .dot(s.normals[nn.index].cast<double>());
    t2r_plane += e * e;
  }
  double r2t_sum = 0, r2t_sq = 0, r2t_max = 0, r2t_plane = 0;
  for (size_t i = 0; i < s.reference.size(); ++i) {
    const auto nn = BruteForceNearest(s.reference[i], s.test);
    r2t_sum += std::sqrt(nn.distance_sq);
    r2t_sq += nn.distance_sq;
    r2t_max = std::max(r2t_max, std::sqrt(nn.distance_sq));
    const double e = (s.reference[i].cast<double>() - s.test[nn.index].cast<double>())
                         .dot(s.normals[i].cast<double>());
    r2t_plane += e * e;
  }
  const double nt = s.test.size(), nr = s.reference.size();
  const double tol = 1e-9;
  EXPECT_NEAR(m.raw.test_to_reference.mean, t2r_sum / nt, tol);
  EXPECT_NEAR(m.raw.reference_to_test.mean, r2t_sum / nr, tol);
  EXPECT_NEAR(m.raw.test_to_reference.rms, std::sqrt(t2r_sq / nt), tol);
  EXPECT_NEAR(m.raw.test_to_reference.max, t2r_max, tol);
  EXPECT_NEAR(m.raw.reference_to_test.max, r2t_max, tol);
  EXPECT_NEAR(m.raw.chamfer, 0.5 * (t2r_sum / nt + r2t_sum / nr), tol);
  EXPECT_NEAR(m.raw.hausdorff, std::max(t2r_max, r2t_max), tol);
  EXPECT_NEAR(m.normalised.chamfer, m.raw.chamfer / s.diagonal, tol);
  EXPECT_NEAR(m.normalised.hausdorff, m.raw.hausdorff / s.diagonal, tol);

  const double d1 = std::max(t2r_sq / nt, r2t_sq / nr);
  EXPECT_NEAR(m.d1.mse, d1, 1e-12);
  EXPECT_NEAR(m.d1.psnr_db, 10 * std::log10(s.diagonal * s.diagonal / d1), 1e-9);
  const double d2 = std::max(t2r_plane / nt, r2t_plane / nr);
  EXPECT_NEAR(m.d2.mse_test_to_reference, t2r_plane / nt, 1e-12);
  EXPECT_NEAR(m.d2.mse_reference_to_test, r2t_plane / nr, 1e-12);
  EXPECT_NEAR(m.d2.psnr_db, 10 * std::log10(s.diagonal * s.diagonal / d2), 1e-9);
  EXPECT_LE(m.d2.mse, m.d1.mse);  // a projection is never longer than the vector
  std::printf("random clouds: chamfer %.6f, hausdorff %.6f, D1 %.3f dB, D2 %.3f dB\n",
              m.normalised.chamfer, m.normalised.hausdorff, m.d1.psnr_db, m.d2.psnr_db);
}

TEST(CloudMetricsTest, CloudAgainstItselfIsZeroWithInfinitePsnr) {
  Clouds s;
  s.reference = RandomPoints(1000, 31);
  s.test = s.reference;
  std::reverse(s.test.begin(), s.test.end());
  s.normals = RandomUnitVectors(s.reference.size(), 32);
  s.diagonal = BoundingBox(s.reference).Diagonal();
  const CloudMetrics m = s.Run();
  EXPECT_EQ(m.raw.chamfer, 0);
  EXPECT_EQ(m.raw.hausdorff, 0);
  EXPECT_EQ(m.d1.mse, 0);
  EXPECT_EQ(m.d2.mse, 0);
  EXPECT_EQ(m.d1.psnr_db, std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.d2.psnr_db, std::numeric_limits<double>::infinity());
}

// A planar grid of spacing h shifted by t with every |t_k| < h / 2: each point's nearest
// neighbour is its own shifted copy, so Chamfer = Hausdorff = |t| and D2 (normals +z) sees t_z.
TEST(CloudMetricsTest, ShiftedGridHasKnownDistances) {
  Clouds s;
  const float h = 0.02f;
  for (int i = 0; i < 50; ++i) {
    for (int j = 0; j < 40; ++j) s.reference.push_back(Vec3f(i * h, j * h, 0));
  }
  const Vec3f t(0.003f, -0.004f, 0.002f);
  for (const Vec3f& p : s.reference) s.test.push_back(p + t);
  s.normals.assign(s.reference.size(), Vec3f::UnitZ());
  s.diagonal = BoundingBox(s.reference).Diagonal();
  const CloudMetrics m = s.Run();
  const double shift = t.cast<double>().norm();
  const double tol = 1e-7;  // the float coordinates of the shifted copy
  EXPECT_NEAR(m.raw.test_to_reference.mean, shift, tol);
  EXPECT_NEAR(m.raw.reference_to_test.mean, shift, tol);
  EXPECT_NEAR(m.raw.chamfer, shift, tol);
  EXPECT_NEAR(m.raw.hausdorff, shift, tol);
  EXPECT_NEAR(m.normalised.chamfer, shift / s.diagonal, tol);
  EXPECT_NEAR(m.d1.psnr_db, 10 * std::log10(s.diagonal * s.diagonal / (shift * shift)), 1e-4);
  EXPECT_NEAR(m.d2.psnr_db, 10 * std::log10(s.diagonal * s.diagonal / (0.002 * 0.002)), 1e-3);
  std::printf("shifted grid: |t| = %.6f, chamfer %.6f (%.3e of the diagonal), D1 %.3f dB\n", shift,
              m.raw.chamfer, m.normalised.chamfer, m.d1.psnr_db);
}

TEST(ReferenceNormalsTest, GivenNormalsAreKeptAndMissingOnesMatchBruteForcePca) {
  auto points = RandomPoints(800, 41);
  for (Vec3f& p : points) p.z() = 0.3f * p.x() + 0.01f * p.z();  // a thin slanted slab
  std::vector<Vec3f> normals(points.size(), Vec3f(0, 0, 2));
  for (size_t i = 0; i < normals.size(); i += 3) normals[i] = Vec3f::Zero();  // unusable
  const PointKdTree tree(points);
  uint64_t estimated = 0;
  const auto out = ReferenceNormals(tree, points, normals, 16, estimated);
  EXPECT_EQ(estimated, (points.size() + 2) / 3);
  for (size_t i = 0; i < points.size(); ++i) {
    if (i % 3 != 0) {
      EXPECT_EQ(out[i], Vec3f::UnitZ()) << i;
      continue;
    }
    std::vector<std::pair<double, uint32_t>> by_distance;
    for (uint32_t j = 0; j < points.size(); ++j) {
      by_distance.push_back({(points[j] - points[i]).cast<double>().squaredNorm(), j});
    }
    std::partial_sort(by_distance.begin(), by_distance.begin() + 16, by_distance.end());
    std::vector<Vec3f> near;
    for (int k = 0; k < 16; ++k) near.push_back(points[by_distance[k].second]);
    const Vec3f brute = AnalyzePoints(near).e0().cast<float>();
    EXPECT_GT(std::abs(brute.dot(out[i])), 0.9999f) << i;
  }
  // Without any normals every one is estimated, and they are the slab's normal.
  const auto all = ReferenceNormals(tree, points, {}, 16, estimated);
  EXPECT_EQ(estimated, points.size());
  const Vec3f slab = Vec3f(-0.3f, 0, 1).normalized();
  size_t aligned = 0;
  for (const Vec3f& n : all) aligned += std::abs(n.dot(slab)) > 0.99f;
  EXPECT_GT(aligned, points.size() * 95 / 100);
}

TEST(PsnrTest, DefinitionAndInfinity) {
  EXPECT_DOUBLE_EQ(PsnrDb(1.0, 10.0), 20.0);
  EXPECT_DOUBLE_EQ(PsnrDb(0.01, 1.0), 20.0);
  EXPECT_EQ(PsnrDb(0.0, 1.0), std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace pcm

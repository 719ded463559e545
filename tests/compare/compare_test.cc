#include "core/compare/compare.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include "core/geometry/box.h"
#include "core/simplify/simplify.h"
#include "tests/compare/brute_force.h"
#include "tests/support/models.h"

namespace pcm {
namespace {

using testing::Batch;
using testing::RandomPoints;

Status Error(const PointBatch& original, const PointBatch& test, const TriangleMesh* mesh = nullptr,
             const CompareOptions& options = {}) {
  auto r = Compare(original, test, mesh, options);
  return r.ok() ? Status::Ok() : r.status();
}

void ExpectInvalid(const Status& s, const std::string& fragment) {
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.ToString();
  EXPECT_NE(s.message().find(fragment), std::string::npos) << s.ToString();
}

TEST(CompareTest, BadInputGivesClearErrors) {
  const auto points = RandomPoints(200, 91);
  const PointBatch cloud = Batch(points);
  ExpectInvalid(Error(PointBatch{}, cloud), "original cloud has no points");
  ExpectInvalid(Error(cloud, PointBatch{}), "test cloud has no points");

  PointBatch with_nan = cloud.Clone();
  with_nan.positions()[17].y() = std::numeric_limits<float>::quiet_NaN();
  ExpectInvalid(Error(cloud, with_nan), "test cloud's point 17 has a non-finite coordinate");

  PointBatch one_spot;
  for (int i = 0; i < 10; ++i) one_spot.Append(Vec3f(1, 2, 3));
  ExpectInvalid(Error(one_spot, cloud), "zero diagonal");

  // Nothing in common: the test cloud 3 diagonals away. Half a diagonal away is still compared.
  const float diagonal = BoundingBox(points).Diagonal();
  PointBatch far = cloud.Clone(), near = cloud.Clone();
  for (Vec3f& p : far.positions()) p.x() += 4 * diagonal;
  for (Vec3f& p : near.positions()) p.x() += 1.5f * diagonal;
  ExpectInvalid(Error(cloud, far), "nothing in common");
  EXPECT_TRUE(Error(cloud, near).ok());

  CompareOptions compact;
  compact.mode = CompareMode::kCompact;
  ExpectInvalid(Error(cloud, cloud, nullptr, compact), "compact mode needs a test cloud sparser");

  TriangleMesh mesh;
  mesh.vertices = {Vec3f::Zero(), Vec3f::UnitX(), Vec3f::UnitY()};
  mesh.faces = {{0, 1, 3}};
  ExpectInvalid(Error(cloud, cloud, &mesh), "mesh: mesh face 0 uses vertex 3");

  CompareOptions bad;
  bad.compact_below = 0;
  ExpectInvalid(Error(cloud, cloud, nullptr, bad), "compact_below");
  bad = {};
  bad.normal_neighbours = 2;
  ExpectInvalid(Error(cloud, cloud, nullptr, bad), "normal_neighbours");
  bad = {};
  bad.refined.octree.leaf_capacity = 0;
  ExpectInvalid(Error(cloud, cloud, nullptr, bad), "refined: leaf capacity");
}

TEST(CompareTest, AutoModeFollowsTheDensity) {
  const auto points = RandomPoints(2000, 92);
  const PointBatch original = Batch(points);
  const PointBatch half = Batch(std::span<const Vec3f>(points).first(1000));
  const PointBatch most = Batch(std::span<const Vec3f>(points).first(1900));
  auto r = Compare(original, half, nullptr);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->mode, CompareMode::kCompact);
  EXPECT_TRUE(r->compact.has_value());
  EXPECT_FALSE(r->refined.has_value());
  r = Compare(original, most, nullptr);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->mode, CompareMode::kRefined);
  EXPECT_TRUE(r->refined.has_value());
  CompareOptions refined;
  refined.mode = CompareMode::kRefined;  // the thesis's Table 13 compares at 65 % too
  r = Compare(original, half, nullptr, refined);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->mode, CompareMode::kRefined);
  EXPECT_FALSE(r->compact.has_value());
}

TEST(CompareTest, CloudAgainstItself) {
  const auto model = testing::SampleModel("fandisk.off", 100'000, 7);
  const PointBatch& cloud = model.samples.points;
  auto r = Compare(cloud, cloud, &model.mesh);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->mode, CompareMode::kRefined);
  const CloudMetrics& m = r->metrics;
  EXPECT_EQ(m.raw.chamfer, 0);
  EXPECT_EQ(m.raw.hausdorff, 0);
  EXPECT_EQ(m.d1.psnr_db, std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.d2.psnr_db, std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.normals_estimated, 0u);  // the samples carry their faces' normals
  ASSERT_TRUE(r->mesh.has_value());
  EXPECT_LT(r->mesh->normalised.max, 1e-6);
  const RefinedReport& f = *r->refined;
  for (int c = 0; c < kFeatureCount; ++c) EXPECT_EQ(f.loss[c].lost(c), 0u);
  EXPECT_EQ(f.total_thesis, 0);
  EXPECT_EQ(f.total_rms, 0);
}

// Clouds read with different origins (georeferenced files) and a mesh in absolute coordinates
// are put in the original's frame before comparing: the same cloud, read twice with origins a
// few units apart, compares as itself.
TEST(CompareTest, CloudsWithDifferentOriginsCompareInTheOriginalsFrame) {
  auto model = testing::SampleModel("fandisk.off", 20'000, 7);
  const Vec3d place(1'000, 2'000, 0);  // where the model lies, absolute
  const Vec3d original_origin = place, test_origin = place + Vec3d(3, -2, 1);
  PointBatch original = model.samples.points.Clone(), test = model.samples.points.Clone();
  for (Vec3f& p : test.positions()) p = (p.cast<double>() + place - test_origin).cast<float>();
  TriangleMesh mesh = model.mesh;  // absolute, as a mesh file holds it
  for (Vec3f& v : mesh.vertices) v = (v.cast<double>() + place).cast<float>();
  IntoOriginalFrame(original_origin, test, test_origin, &mesh);
  auto r = Compare(original, test, &mesh);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_LT(r->metrics.normalised.hausdorff, 1e-6);  // float rounding of small offsets
  ASSERT_TRUE(r->mesh.has_value());
  // The mesh's own float coordinates near 2 000 are 1.2e-4 apart.
  EXPECT_LT(r->mesh->normalised.max, 1e-4);
}

// The whole compact path on the bunny at 1 M points, simplified to 10 %, with the mesh: timed.
TEST(CompareTest, SimplifiedBunnyAtOneMillionPoints) {
  const auto model = testing::SampleModel("bunny.off", 1'000'000, 7);
  const PointBatch& dense = model.samples.points;
  PointBatch positions;
  for (const Vec3f& p : dense.positions()) positions.Append(p);
  auto simplified = Simplify(std::move(positions), SimplifyOptions{});
  ASSERT_TRUE(simplified.ok());
  auto r = Compare(dense, simplified->points, &model.mesh);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const CloudMetrics& m = r->metrics;
  const CompactReport& c = *r->compact;
  std::printf(
      "bunny 1M vs 10 %%: chamfer %.3e (t->o %.3e, o->t %.3e), hausdorff %.3e, D1 %.2f dB, "
      "D2 %.2f dB; mesh mean %.3e rms %.3e max %.3e; delta %.4f; %.2f s (metrics %.2f, mesh "
      "%.2f, compact %.2f)\n",
      m.normalised.chamfer, m.normalised.test_to_reference.mean,
      m.normalised.reference_to_test.mean, m.normalised.hausdorff, m.d1.psnr_db, m.d2.psnr_db,
      r->mesh->normalised.mean, r->mesh->normalised.rms, r->mesh->normalised.max, c.overall.delta,
      r->seconds_total, r->seconds_metrics, r->seconds_mesh, r->seconds_mode);
  EXPECT_EQ(r->mode, CompareMode::kCompact);
  // Compact points are original points (or means of a few): on the surface, near the original.
  EXPECT_LT(r->mesh->normalised.mean, 1e-4);
  EXPECT_LT(m.normalised.test_to_reference.mean, m.normalised.reference_to_test.mean);
  EXPECT_GT(m.d1.psnr_db, 40);
  EXPECT_GT(m.d2.psnr_db, m.d1.psnr_db);  // sparse samples of a smooth surface: error is tangent
}

// Refined mode at 1 M points against another 1 M sample of the surface, with the mesh (the time
// is printed; tests/bench measures speed).
TEST(CompareTest, RefinedModeAtOneMillionPoints) {
  const auto model = testing::SampleModel("bunny.off", 1'000'000, 7);
  const auto other = testing::SampleModel("bunny.off", 1'000'000, 8);
  auto r = Compare(model.samples.points, other.samples.points, &model.mesh);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const RefinedReport& f = *r->refined;
  std::printf(
      "bunny 1M vs another 1M sample: chamfer %.3e, D1 %.2f dB, D2 %.2f dB; missed crease %ld "
      "corner %ld; total thesis %.4f %%, rms %.3f %%; %.2f s (metrics %.2f, mesh %.2f, refined "
      "%.2f)\n",
      r->metrics.normalised.chamfer, r->metrics.d1.psnr_db, r->metrics.d2.psnr_db, f.missed[1],
      f.missed[2], 100 * f.total_thesis, 100 * f.total_rms, r->seconds_total, r->seconds_metrics,
      r->seconds_mesh, r->seconds_mode);
  EXPECT_EQ(r->mode, CompareMode::kRefined);
  EXPECT_LT(r->mesh->normalised.max, 1e-6);
}

TEST(CompareTest, SameReportForAnyThreadCount) {
  const auto model = testing::SampleModel("fandisk.off", 60'000, 11);
  PointBatch original;
  for (const Vec3f& p : model.samples.points.positions()) original.Append(p);  // no normals
  const auto other = testing::SampleModel("fandisk.off", 30'000, 12);
  auto run = [&](int threads, const PointBatch& test) {
    tbb::task_arena arena(threads);
    return arena.execute([&] { return Compare(original, test, &model.mesh); });
  };
  for (const PointBatch* test : {&other.samples.points, &model.samples.points}) {
    auto one = run(1, *test), two = run(2, *test);
    ASSERT_TRUE(one.ok() && two.ok());
    const CloudMetrics &a = one->metrics, &b = two->metrics;
    EXPECT_EQ(a.raw.chamfer, b.raw.chamfer);
    EXPECT_EQ(a.raw.hausdorff, b.raw.hausdorff);
    EXPECT_EQ(a.d1.mse, b.d1.mse);
    EXPECT_EQ(a.d2.mse, b.d2.mse);
    EXPECT_EQ(a.normals_estimated, original.size());
    EXPECT_EQ(one->mesh->raw.mean, two->mesh->raw.mean);
    if (one->compact) {
      EXPECT_EQ(one->compact->overall.delta, two->compact->overall.delta);
    } else {
      EXPECT_EQ(one->refined->total_rms, two->refined->total_rms);
      EXPECT_EQ(one->refined->crease.accumulated, two->refined->crease.accumulated);
    }
  }
}

}  // namespace
}  // namespace pcm

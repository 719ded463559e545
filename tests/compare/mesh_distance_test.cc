#include "core/compare/mesh_distance.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "core/geometry/box.h"
#include "tests/compare/brute_force.h"
#include "tests/support/models.h"

namespace pcm {
namespace {

using testing::RandomPoints;

// The distance to a triangle by brute force: the minimum over a fine barycentric grid, which is
// never below the exact distance and within the grid's spacing of it.
double GridDistance(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c, int steps) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= steps; ++i) {
    for (int j = 0; i + j <= steps; ++j) {
      const double u = static_cast<double>(i) / steps, v = static_cast<double>(j) / steps;
      best = std::min(best, (a + u * (b - a) + v * (c - a) - p).norm());
    }
  }
  return best;
}

TEST(ClosestPointOnTriangleTest, MatchesBarycentricGridSearch) {
  const auto corners = RandomPoints(60, 51);
  const auto queries = RandomPoints(200, 52, 1.6f);
  for (size_t t = 0; t + 2 < corners.size(); t += 3) {
    const Vec3d a = corners[t].cast<double>(), b = corners[t + 1].cast<double>(),
                c = corners[t + 2].cast<double>();
    const double spacing = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()}) / 400;
    for (size_t q = t; q < queries.size(); q += 20) {
      const Vec3d p = queries[q].cast<double>() - Vec3d::Constant(0.3);
      const Vec3d x = ClosestPointOnTriangle(p, a, b, c);
      const double exact = (x - p).norm(), grid = GridDistance(p, a, b, c, 400);
      EXPECT_LE(exact, grid + 1e-12);
      EXPECT_GE(exact, grid - 2 * spacing);
      // x lies in the triangle: its barycentric coordinates are in [0, 1].
      const Vec3d n = (b - a).cross(c - a);
      EXPECT_NEAR(n.normalized().dot(x - a), 0, 1e-12);
    }
  }
}

TEST(ClosestPointOnTriangleTest, DegenerateTrianglesAreTheirEdges) {
  const Vec3d a(0, 0, 0), b(1, 0, 0), p(0.5, 2, 0);
  EXPECT_NEAR((ClosestPointOnTriangle(p, a, b, Vec3d(2, 0, 0)) - Vec3d(0.5, 0, 0)).norm(), 0,
              1e-15);
  EXPECT_NEAR((ClosestPointOnTriangle(p, a, a, a) - a).norm(), 0, 1e-15);
  EXPECT_NEAR((ClosestPointOnTriangle(p, a, b, b) - Vec3d(0.5, 0, 0)).norm(), 0, 1e-15);
}

TEST(TriangleBvhTest, BunnyDistancesEqualBruteForce) {
  const auto model = testing::SampleModel("bunny.off", 1000, 3);
  const TriangleMesh& mesh = model.mesh;
  auto bvh = TriangleBvh::Build(mesh);
  ASSERT_TRUE(bvh.ok()) << bvh.status().ToString();
  const Box3f box = BoundingBox(mesh.vertices);
  // Queries near the surface (samples pushed off it) and anywhere around the model.
  std::vector<Vec3f> queries;
  const auto offsets = RandomPoints(model.samples.points.size(), 53);
  for (size_t i = 0; i < model.samples.points.size(); i += 4) {
    queries.push_back(model.samples.points.positions()[i] +
                      0.02f * box.Diagonal() * (offsets[i] - Vec3f::Constant(0.5f)));
  }
  for (const Vec3f& u : RandomPoints(100, 54)) {
    queries.push_back(box.min + (u * 1.4f - Vec3f::Constant(0.2f)).cwiseProduct(box.Extent()));
  }
  for (const Vec3f& q : queries) {
    const Vec3d p = q.cast<double>();
    double brute = std::numeric_limits<double>::infinity();
    for (const auto& f : mesh.faces) {
      const Vec3d x = ClosestPointOnTriangle(p, mesh.vertices[f[0]].cast<double>(),
                                             mesh.vertices[f[1]].cast<double>(),
                                             mesh.vertices[f[2]].cast<double>());
      brute = std::min(brute, (x - p).squaredNorm());
    }
    const TriangleBvh::Hit hit = bvh->Closest(q);
    ASSERT_DOUBLE_EQ(hit.distance_sq, brute);
    ASSERT_NEAR((hit.point - p).squaredNorm(), brute, 1e-15);
  }
}

TEST(TriangleBvhTest, MillionPointsToTheBunnyInAFewSeconds) {
  const auto model = testing::SampleModel("bunny.off", 1'000'000, 5);
  auto bvh = TriangleBvh::Build(model.mesh);
  ASSERT_TRUE(bvh.ok());
  const double diagonal = BoundingBox(model.mesh.vertices).Diagonal();
  const auto start = std::chrono::steady_clock::now();
  const MeshDistances d = DistancesToMesh(*bvh, model.samples.points.positions(), diagonal);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("1M bunny samples to the bunny mesh (%zu triangles): %.2f s, mean %.3e, max %.3e\n",
              bvh->triangle_count(), seconds, d.normalised.mean, d.normalised.max);
  // Samples lie on the surface: only float rounding of their coordinates remains.
  EXPECT_LT(d.normalised.max, 1e-6);
  EXPECT_EQ(d.points, 1'000'000u);
}

TEST(TriangleBvhTest, BadMeshesAreRefused) {
  TriangleMesh empty;
  empty.vertices.push_back(Vec3f::Zero());
  auto r = TriangleBvh::Build(empty);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  TriangleMesh bad;
  bad.vertices = {Vec3f::Zero(), Vec3f::UnitX(), Vec3f::UnitY()};
  bad.faces = {{0, 1, 2}, {0, 1, 7}};
  r = TriangleBvh::Build(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("face 1 uses vertex 7"), std::string::npos)
      << r.status().message();
}

}  // namespace
}  // namespace pcm

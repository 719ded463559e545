#include "core/sampling/surface_sampler.h"

#include <gtest/gtest.h>

#include "core/base/point_limits.h"
#include "core/geometry/box.h"
#include "tests/support/test_support.h"

namespace pcm {
namespace {

// Two triangles: a unit right triangle in z = 0 and one three times its area in x = 5.
TriangleMesh TwoTriangles() {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 0, 0}, {5, 3, 0}, {5, 0, 1}};
  mesh.faces = {{0, 1, 2}, {3, 4, 5}};
  return mesh;
}

TEST(SurfaceSamplerTest, AreaWeightedAndOnTheFaces) {
  const TriangleMesh mesh = TwoTriangles();
  auto sampler = SurfaceSampler::Create(mesh, 3);
  ASSERT_TRUE(sampler.ok());
  const SurfaceSamples s = sampler->Next(40000);
  size_t on_second = 0;
  for (size_t i = 0; i < s.faces.size(); ++i) {
    const Vec3f& p = s.points.positions()[i];
    if (s.faces[i] == 1) {
      ++on_second;
      EXPECT_FLOAT_EQ(p.x(), 5);
      EXPECT_EQ(s.points.normals()[i], Vec3f(1, 0, 0));
    } else {
      EXPECT_FLOAT_EQ(p.z(), 0);
      EXPECT_LE(p.x() + p.y(), 1 + 1e-6f);
      EXPECT_EQ(s.points.normals()[i], Vec3f(0, 0, 1));
    }
  }
  // Expected share 3/4; 40k samples give a standard deviation of about 0.2 %.
  EXPECT_NEAR(double(on_second) / s.faces.size(), 0.75, 0.01);
}

TEST(SurfaceSamplerTest, SequenceDependsOnlyOnSeedNotOnChunking) {
  const TriangleMesh mesh = TwoTriangles();
  auto whole = SurfaceSampler::Create(mesh, 9);
  auto pieces = SurfaceSampler::Create(mesh, 9);
  const SurfaceSamples all = whole->Next(1000);
  const SurfaceSamples first = pieces->Next(300), rest = pieces->Next(700);
  for (size_t i = 0; i < 1000; ++i) {
    const Vec3f& q = i < 300 ? first.points.positions()[i] : rest.points.positions()[i - 300];
    ASSERT_EQ(all.points.positions()[i], q) << i;
  }
}

TEST(SurfaceSamplerTest, SourceYieldsTheCountInChunksOfTheBunny) {
  auto mesh = ReadMesh(testing::DataPath("bunny.off"));
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  auto source = OpenSurfaceSampler(*mesh, 100'001, 1, 10'000);
  ASSERT_TRUE(source.ok());
  EXPECT_EQ((*source)->info().point_count, 100'001u);
  size_t total = 0, chunks = 0;
  Box3f box;
  while (true) {
    auto chunk = (*source)->Next();
    ASSERT_TRUE(chunk.ok());
    if (chunk->empty()) break;
    EXPECT_LE(chunk->size(), 10'000u);
    box.Extend(BoundingBox(chunk->positions()));
    total += chunk->size();
    ++chunks;
  }
  EXPECT_EQ(total, 100'001u);
  EXPECT_EQ(chunks, 11u);
  const Box3f mesh_box = BoundingBox(mesh->vertices);
  EXPECT_LE((box.min - mesh_box.min).cwiseAbs().maxCoeff(), 0.01f * mesh_box.Diagonal());
}

TEST(SurfaceSamplerTest, RefusesMeshesWithoutArea) {
  TriangleMesh flat;
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.faces = {{0, 1, 2}};
  EXPECT_EQ(SurfaceSampler::Create(flat, 1).status().code(), StatusCode::kInvalidArgument);
  TriangleMesh bad = flat;
  bad.faces = {{0, 1, 7}};
  auto out_of_range = SurfaceSampler::Create(bad, 1);
  EXPECT_NE(out_of_range.status().message().find("vertex 7"), std::string::npos);
  EXPECT_EQ(OpenSurfaceSampler(TwoTriangles(), 0, 1).status().code(), StatusCode::kInvalidArgument);
}

// A count no cloud can hold (a wrapped -5, 10^12) is refused before any point is made.
TEST(SurfaceSamplerTest, RefusesCountsAboveTheMostACloudHolds) {
  EXPECT_TRUE(OpenSurfaceSampler(TwoTriangles(), kMaxCloudPoints, 1).ok());
  for (const uint64_t count : {kMaxCloudPoints + 1, uint64_t{1'000'000'000'000}, ~uint64_t{4}}) {
    auto refused = OpenSurfaceSampler(TwoTriangles(), count, 1);
    EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument) << count;
    EXPECT_NE(refused.status().message().find(std::to_string(count)), std::string::npos)
        << refused.status().ToString();
  }
}

}  // namespace
}  // namespace pcm
